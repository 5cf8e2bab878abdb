// shadePixel: the final combination of spec §2, the whole-pipeline cases 1-3 of spec §12.1
// and the edge-case rules of spec §3 seen through the full pixel.
#include <array>
#include <vector>

#include "sandref/shading/detail/shade_pixel.h"
#include "support/shading.h"

using namespace sandref;
using namespace sandref::test;

namespace {

constexpr int kNumLayers = static_cast<int>(Layer::Count);

template <typename T>
ShadeResult<T> shadeOne(const ShadeInput<T>& in, const ShadingParams& p, const Vec3T<T>& L,
                        const Vec3T<T>& amb = Vec3T<T>(T(0)), ShadeTrace<T>* tr = nullptr) {
    const std::array<LightSample<T>, 1> lights{LightSample<T>{L, Vec3T<T>(T(1))}};
    return shadePixel<T>(in, p, amb, std::span<const LightSample<T>>(lights), tr);
}

// Every layer switched off; tests switch single layers back on.
ShadingParams allOff() {
    ShadingParams p;
    p.diffuse.enabled = false;
    p.glint.enabled = false;
    p.ocean.enabled = false;
    p.sparkle.enabled = false;
    p.rim.enabled = false;
    return p;
}

void enableOnly(ShadingParams& p, Layer l) {
    p = [&] {
        ShadingParams q = p;
        q.diffuse.enabled = l == Layer::Diffuse;
        q.ocean.enabled = l == Layer::Ocean;
        q.glint.enabled = l == Layer::Glint;
        q.sparkle.enabled = l == Layer::Sparkle;
        q.rim.enabled = l == Layer::Rim;
        return q;
    }();
}

template <typename T>
void checkRgb(const Vec3T<T>& v, const Catch::Matchers::Floating::WithinAbsMatcher& m) {
    CHECK_THAT(double(v.x), m);
    CHECK_THAT(double(v.y), m);
    CHECK_THAT(double(v.z), m);
}

// ShadingParams stores float values (0.6f = 0.600000024), so even the double oracle sees
// parameters rounded to float: half a float ULP, relative.
constexpr double kFloatParamRel = 6e-8;

// A whole-pixel value printed with `digits` significant digits, lobe exponent e.
template <typename T>
Catch::Matchers::Floating::WithinAbsMatcher pixelValue(double expected, double e = 0.0,
                                                       int digits = 7) {
    return Catch::Matchers::WithinAbs(expected,
                                      halfUnitInLastDigit(expected, digits) +
                                          (lobeRelTol<T>(e) + kFloatParamRel) * std::abs(expected));
}

// Float path vs double oracle on the same inputs: the per-pixel tolerance (kPixelAbsTol,
// kPixelRelTol) of spec §12.3 for pixels with a lobe exponent above 64 (the glint has 512).

template <typename T>
ShadeInput<T> randomInput(RandomDirs<T>& rd) {
    ShadeInput<T> in;
    in.N = rd.next();
    in.V = rd.next();
    in.albedo = Vec3T<T>(rd.uniform(0, 1), rd.uniform(0, 1), rd.uniform(0, 1));
    in.roughness = rd.uniform(0, 1);
    in.sparkle = rd.uniform(0, 1);
    return in;
}

} // namespace

TEMPLATE_TEST_CASE("shadePixel: pipeline case 1, N = L = V = up gives 3.6",
                   "[lighting][shader][spec]", float, double) {
    using T = TestType;
    ShadeInput<T> in; // A = 1, P = 0, N = V = up
    const ShadeResult<T> r = shadeOne(in, ShadingParams{}, up<T>());
    checkRgb(r.layer[int(Layer::Diffuse)], pixelValue<T>(1.0));
    checkRgb(r.layer[int(Layer::Ocean)], pixelValue<T>(0.6));
    checkRgb(r.layer[int(Layer::Glint)], pixelValue<T>(2.0));
    CHECK(r.layer[int(Layer::Rim)] == Vec3T<T>(T(0)));
    CHECK(r.layer[int(Layer::Sparkle)] == Vec3T<T>(T(0)));
    checkRgb(r.total, pixelValue<T>(3.6));
    CHECK_FALSE(r.normalFallback);
}

TEMPLATE_TEST_CASE("shadePixel: pipeline case 2, sun at 30 degrees gives 0.6060135",
                   "[lighting][shader][spec]", float, double) {
    using T = TestType;
    ShadeInput<T> in;
    ShadeTrace<T> tr;
    const ShadeResult<T> r = shadeOne(in, ShadingParams{}, dirElevAz<T>(30.0), Vec3T<T>(T(0)), &tr);
    CHECK_THAT(double(tr.lights[0].NoH), specValue<T>(0.8660254));
    checkRgb(r.layer[int(Layer::Diffuse)], pixelValue<T>(0.6));
    // 0.6 * 0.75^16 = 0.00601355766...: the spec truncates it to 0.0060135 (and the total to
    // 0.6060135), so both are compared to one digit fewer than printed.
    checkRgb(r.layer[int(Layer::Ocean)], pixelValue<T>(0.0060135, 32, 4));
    CHECK(double(r.layer[int(Layer::Glint)].x) < 1e-30); // 2 * 0.75^256 ~ 2e-32
    CHECK(r.layer[int(Layer::Rim)] == Vec3T<T>(T(0)));
    checkRgb(r.total, pixelValue<T>(0.6060135, 32, 6));
}

TEMPLATE_TEST_CASE("shadePixel: pipeline case 3, N.L < 0 leaves ambient and rim",
                   "[lighting][shader][spec][edge]", float, double) {
    using T = TestType;
    ShadeInput<T> in;
    in.albedo = Vec3T<T>(T(0.5), T(0.6), T(0.7));
    in.V = dirElevAz<T>(50.0, 90.0);
    in.sparkle = T(1);
    ShadingParams p;
    p.sparkle.enabled = true;
    const Vec3T<T> amb(T(0.1), T(0.2), T(0.3));
    const ShadeResult<T> r = shadeOne(in, p, dirElevAz<T>(-20.0), amb);
    for (Layer l : {Layer::Diffuse, Layer::Ocean, Layer::Glint, Layer::Sparkle}) {
        CHECK(r.layer[int(l)] == Vec3T<T>(T(0)));
    }
    const double f = std::pow(1.0 - std::sin(deg(50.0)), 5.0);
    const double rim[3] = {0.5 * 1.0 * f, 0.5 * 0.9 * f, 0.5 * 0.8 * f};
    const double a[3] = {0.05, 0.12, 0.21};
    for (int k = 0; k < 3; ++k) {
        CHECK_THAT(double(r.layer[int(Layer::Rim)][k]), pixelValue<T>(rim[k], 5, 15));
        CHECK_THAT(double(r.ambient[k]), pixelValue<T>(a[k], 0, 15));
        CHECK_THAT(double(r.total[k]), pixelValue<T>(a[k] + rim[k], 5, 15));
    }
}

TEMPLATE_TEST_CASE("shadePixel: a single enabled layer gives exactly that layer",
                   "[lighting][shader][edge]", float, double) {
    using T = TestType;
    RandomDirs<T> rd(61);
    ShadingParams full;
    full.sparkle.enabled = true;
    for (int i = 0; i < 500; ++i) {
        const ShadeInput<T> in = randomInput(rd);
        const Vec3T<T> L = rd.next();
        const ShadeResult<T> all = shadeOne(in, full, L);
        for (int k = 0; k < kNumLayers; ++k) {
            ShadingParams p = full;
            enableOnly(p, Layer(k));
            const ShadeResult<T> one = shadeOne(in, p, L);
            CHECK(one.total == one.layer[k]);
            CHECK(one.layer[k] == all.layer[k]); // layers do not depend on each other
            for (int o = 0; o < kNumLayers; ++o) {
                if (o != k) {
                    CHECK(one.layer[o] == Vec3T<T>(T(0)));
                }
            }
        }
    }
}

TEMPLATE_TEST_CASE("shadePixel: all layers disabled leaves exactly the ambient",
                   "[lighting][shader][edge]", float, double) {
    using T = TestType;
    ShadeInput<T> in;
    in.albedo = Vec3T<T>(T(0.5), T(0.25), T(1));
    const Vec3T<T> amb(T(0.2), T(0.4), T(0.8));
    const ShadeResult<T> r = shadeOne(in, allOff(), dirElevAz<T>(40.0), amb);
    CHECK(r.total == in.albedo * amb);
    CHECK(r.ambient == in.albedo * amb);
}

TEMPLATE_TEST_CASE("shadePixel: total is the fixed-order sum of the layers", "[lighting][shader]",
                   float, double) {
    using T = TestType;
    RandomDirs<T> rd(67);
    ShadingParams p;
    p.sparkle.enabled = true;
    for (int i = 0; i < 500; ++i) {
        const ShadeInput<T> in = randomInput(rd);
        const Vec3T<T> amb(rd.uniform(0, 0.2), rd.uniform(0, 0.2), rd.uniform(0, 0.2));
        const ShadeResult<T> r = shadeOne(in, p, rd.next(), amb);
        // One light: ambient, rim, diffuse, ocean, glint, sparkle, added in that order.
        Vec3T<T> s = r.ambient;
        s += r.layer[int(Layer::Rim)];
        s += r.layer[int(Layer::Diffuse)];
        s += r.layer[int(Layer::Ocean)];
        s += r.layer[int(Layer::Glint)];
        s += r.layer[int(Layer::Sparkle)];
        CHECK(r.total == s);
    }
}

TEMPLATE_TEST_CASE("shadePixel: light colour scales only the light terms, albedo only diffuse",
                   "[lighting][shader]", float, double) {
    using T = TestType;
    ShadeInput<T> in;
    in.V = dirElevAz<T>(60.0, 180.0);
    in.albedo = Vec3T<T>(T(0.5));
    in.sparkle = T(1);
    ShadingParams p;
    p.sparkle.enabled = true;
    const Vec3T<T> L = dirElevAz<T>(60.0);
    const std::array<LightSample<T>, 1> white{LightSample<T>{L, Vec3T<T>(T(1))}};
    const std::array<LightSample<T>, 1> red{LightSample<T>{L, Vec3T<T>(T(2), T(0), T(0))}};
    const ShadeResult<T> w = shadePixel<T>(in, p, Vec3T<T>(T(0)), white);
    const ShadeResult<T> rr = shadePixel<T>(in, p, Vec3T<T>(T(0)), red);
    for (Layer l : {Layer::Diffuse, Layer::Ocean, Layer::Glint, Layer::Sparkle}) {
        CHECK(rr.layer[int(l)].x == T(2) * w.layer[int(l)].x);
        CHECK(rr.layer[int(l)].y == T(0));
    }
    CHECK(rr.layer[int(Layer::Rim)] == w.layer[int(Layer::Rim)]);
    ShadeInput<T> dark = in;
    dark.albedo = Vec3T<T>(T(0));
    const ShadeResult<T> d = shadePixel<T>(dark, p, Vec3T<T>(T(0)), white);
    CHECK(d.layer[int(Layer::Diffuse)] == Vec3T<T>(T(0)));
    CHECK(d.layer[int(Layer::Ocean)] == w.layer[int(Layer::Ocean)]);
    CHECK(d.layer[int(Layer::Glint)] == w.layer[int(Layer::Glint)]);
}

TEMPLATE_TEST_CASE("shadePixel: lights are summed in index order", "[lighting][shader]", float,
                   double) {
    using T = TestType;
    RandomDirs<T> rd(71);
    const ShadingParams p;
    for (int i = 0; i < 200; ++i) {
        const ShadeInput<T> in = randomInput(rd);
        const LightSample<T> a{rd.next(), Vec3T<T>(T(0.7), T(0.8), T(0.9))};
        const LightSample<T> b{rd.next(), Vec3T<T>(T(0.3), T(0.2), T(0.1))};
        const std::array<LightSample<T>, 2> both{a, b};
        const std::array<LightSample<T>, 1> la{a}, lb{b};
        const ShadeResult<T> r2 = shadePixel<T>(in, p, Vec3T<T>(T(0)), both);
        const ShadeResult<T> ra = shadePixel<T>(in, p, Vec3T<T>(T(0)), la);
        const ShadeResult<T> rb = shadePixel<T>(in, p, Vec3T<T>(T(0)), lb);
        for (Layer l : {Layer::Diffuse, Layer::Ocean, Layer::Glint}) {
            CHECK(r2.layer[int(l)] == ra.layer[int(l)] + rb.layer[int(l)]);
        }
    }
}

TEMPLATE_TEST_CASE("shadePixel: non-sand pixels get plain Lambert only", "[lighting][shader]",
                   float, double) {
    using T = TestType;
    RandomDirs<T> rd(73);
    ShadingParams p;
    p.sand = false;
    p.sparkle.enabled = true;
    for (int i = 0; i < 500; ++i) {
        const ShadeInput<T> in = randomInput(rd);
        const Vec3T<T> L = rd.next();
        const Vec3T<T> amb(T(0.1));
        const ShadeResult<T> r = shadeOne(in, p, L, amb);
        const Vec3T<T> d =
            Vec3T<T>(T(1)) * (in.albedo * sat(dot3(safeNormalize(in.N, up<T>()), L)));
        CHECK(r.layer[int(Layer::Diffuse)] == d);
        CHECK(r.total == in.albedo * amb + d);
        for (Layer l : {Layer::Ocean, Layer::Glint, Layer::Sparkle, Layer::Rim}) {
            CHECK(r.layer[int(l)] == Vec3T<T>(T(0)));
        }
    }
}

TEMPLATE_TEST_CASE("shadePixel: maskSpecByNdotL removes specular from the back-lit side",
                   "[lighting][shader][edge]", float, double) {
    using T = TestType;
    ShadeInput<T> in;
    in.V = dirElevAz<T>(80.0, 180.0);
    const Vec3T<T> L = dirElevAz<T>(-10.0); // N.L < 0, but H is 45 degrees from N
    ShadingParams p;
    const ShadeResult<T> masked = shadeOne(in, p, L);
    CHECK(masked.layer[int(Layer::Ocean)] == Vec3T<T>(T(0)));
    p.maskSpecByNdotL = false;
    const ShadeResult<T> open = shadeOne(in, p, L);
    const double expected = 0.6 * std::pow(std::cos(deg(45.0)), 32.0);
    CHECK_THAT(double(open.layer[int(Layer::Ocean)].x), pixelValue<T>(expected, 32, 15));
    CHECK(open.layer[int(Layer::Diffuse)] == Vec3T<T>(T(0))); // sat(N.L) stays 0
}

TEMPLATE_TEST_CASE("shadePixel: zero and NaN normals shade as (0,1,0) and are flagged",
                   "[lighting][shader][edge]", float, double) {
    using T = TestType;
    ShadeInput<T> ref;
    ref.V = dirElevAz<T>(35.0, 200.0);
    const Vec3T<T> L = dirElevAz<T>(25.0, 10.0);
    const ShadeResult<T> good = shadeOne(ref, ShadingParams{}, L);
    CHECK_FALSE(good.normalFallback);
    for (const Vec3T<T>& bad : {Vec3T<T>(T(0)), Vec3T<T>(std::numeric_limits<T>::quiet_NaN())}) {
        ShadeInput<T> in = ref;
        in.N = bad;
        const ShadeResult<T> r = shadeOne(in, ShadingParams{}, L);
        CHECK(r.normalFallback);
        CHECK(r.total == good.total);
    }
}

TEMPLATE_TEST_CASE("shadePixel: L + V ~ 0 turns off ocean and glint, even with exponent 0",
                   "[lighting][shader][edge]", float, double) {
    using T = TestType;
    ShadeInput<T> in;
    in.N = dirElevAz<T>(70.0);
    const Vec3T<T> L = dirElevAz<T>(60.0, 30.0);
    in.V = -L;
    ShadingParams p;
    p.maskSpecByNdotL = false;
    p.ocean.exponent = 0.0f;
    p.glint.exponent = 0.0f;
    const ShadeResult<T> r = shadeOne(in, p, L);
    CHECK(r.layer[int(Layer::Ocean)] == Vec3T<T>(T(0)));
    CHECK(r.layer[int(Layer::Glint)] == Vec3T<T>(T(0)));
    CHECK(r.layer[int(Layer::Rim)].x == T(0.5)); // N.V < 0: full rim
}

TEMPLATE_TEST_CASE("shadePixel: exponent 0 makes a lobe a masked constant",
                   "[lighting][shader][edge]", float, double) {
    using T = TestType;
    ShadeInput<T> in;
    in.V = dirElevAz<T>(20.0, 120.0);
    ShadingParams p;
    p.ocean.exponent = 0.0f;
    const ShadeResult<T> lit = shadeOne(in, p, dirElevAz<T>(5.0, 300.0));
    checkRgb(lit.layer[int(Layer::Ocean)], pixelValue<T>(0.6));
    const ShadeResult<T> back = shadeOne(in, p, dirElevAz<T>(-5.0, 300.0));
    CHECK(back.layer[int(Layer::Ocean)] == Vec3T<T>(T(0)));
}

TEMPLATE_TEST_CASE("shadePixel: sparkle value 0 gives no sparkle for any geometry",
                   "[lighting][shader][spec]", float, double) {
    using T = TestType;
    RandomDirs<T> rd(79);
    ShadingParams p;
    p.sparkle.enabled = true;
    for (int i = 0; i < 500; ++i) {
        ShadeInput<T> in = randomInput(rd);
        in.sparkle = T(0);
        CHECK(shadeOne(in, p, rd.next()).layer[int(Layer::Sparkle)] == Vec3T<T>(T(0)));
    }
    // Spec §10: V = R gives S_sp = 1, the layer is E k_sp C_sp P.
    ShadeInput<T> in;
    in.sparkle = T(0.5);
    in.V = Vec3T<T>(-dirElevAz<T>(30.0).x, dirElevAz<T>(30.0).y, T(0));
    const ShadeResult<T> r = shadeOne(in, p, dirElevAz<T>(30.0));
    checkRgb(r.layer[int(Layer::Sparkle)], pixelValue<T>(1.5, 32));
}

TEMPLATE_TEST_CASE("shadePixel: finite, non-negative for random inputs and every model",
                   "[lighting][shader][property]", float, double) {
    using T = TestType;
    RandomDirs<T> rd(83);
    ShadingParams p;
    p.sparkle.enabled = true;
    for (DiffuseModel m : {DiffuseModel::Contrast, DiffuseModel::Lambert, DiffuseModel::OrenNayar,
                           DiffuseModel::OrenNayarContrast}) {
        p.diffuse.model = m;
        for (int i = 0; i < 5000; ++i) {
            const ShadeResult<T> r = shadeOne(randomInput(rd), p, rd.next(), Vec3T<T>(T(0.05)));
            for (int k = 0; k < 3; ++k) {
                REQUIRE(std::isfinite(r.total[k]));
                REQUIRE(r.total[k] >= T(0));
                for (int l = 0; l < kNumLayers; ++l) {
                    REQUIRE(r.layer[l][k] >= T(0));
                }
            }
        }
    }
}

TEST_CASE("shadePixel: float path within the replay tolerance of the double oracle",
          "[lighting][shader][reference]") {
    RandomDirs<double> rd(89);
    ShadingParams p;
    p.sparkle.enabled = true;
    int n = 0;
    for (DiffuseModel m : {DiffuseModel::Contrast, DiffuseModel::OrenNayar}) {
        p.diffuse.model = m;
        for (int i = 0; i < 5000; ++i) {
            const ShadeInput<double> ind = randomInput(rd);
            const DVec3 L = rd.next();
            // The float inputs are the double ones rounded; the oracle runs on those same values.
            ShadeInput<float> inf;
            inf.N = Vec3(ind.N);
            inf.V = Vec3(ind.V);
            inf.albedo = Vec3(ind.albedo);
            inf.roughness = float(ind.roughness);
            inf.sparkle = float(ind.sparkle);
            ShadeInput<double> same;
            same.N = DVec3(inf.N);
            same.V = DVec3(inf.V);
            same.albedo = DVec3(inf.albedo);
            same.roughness = double(inf.roughness);
            same.sparkle = double(inf.sparkle);
            const ShadeResult<float> rf = shadeOne(inf, p, Vec3(L));
            const ShadeResult<double> rdd = shadeOne(same, p, DVec3(Vec3(L)));
            for (int k = 0; k < 3; ++k) {
                const double d = rdd.total[k];
                CHECK(std::abs(double(rf.total[k]) - d) <= kPixelAbsTol + kPixelRelTol * d);
                ++n;
            }
        }
    }
    CHECK(n == 2 * 5000 * 3);
}

TEMPLATE_TEST_CASE("shadePixel: the trace records the values it shaded with",
                   "[lighting][shader][trace]", float, double) {
    using T = TestType;
    RandomDirs<T> rd(97);
    ShadingParams p;
    p.sparkle.enabled = true;
    p.diffuse.model = DiffuseModel::OrenNayar;
    for (int i = 0; i < 300; ++i) {
        ShadeInput<T> in = randomInput(rd);
        in.N = in.N * T(3); // not unit: the trace shows the normalised N
        const Vec3T<T> L = rd.next();
        ShadeTrace<T> tr;
        const ShadeResult<T> plain = shadeOne(in, p, L);
        const ShadeResult<T> traced = shadeOne(in, p, L, Vec3T<T>(T(0)), &tr);
        CHECK(plain.total == traced.total);
        CHECK(tr.total == plain.total);
        const Vec3T<T> N = safeNormalize(in.N, up<T>());
        CHECK(tr.N == N);
        CHECK(tr.Nin == in.N);
        CHECK(tr.NoV == dot3(N, in.V));
        CHECK(tr.lightCount == 1);
        CHECK(tr.tracedLights == 1);
        const LightTerms<T>& lt = tr.lights[0];
        CHECK(lt.NoL == dot3(N, L));
        CHECK(lt.mask == (lt.NoL > T(0) ? T(1) : T(0)));
        CHECK(lt.diffuse.raw == orenNayar(N, L, in.V, orenNayarCoeffs(in.roughness * T(1))));
        CHECK(lt.ocean.raw == blinnPhongLobe(lt.NoH, lt.hValid, T(32)));
        CHECK(lt.glint.raw == blinnPhongLobe(lt.NoH, lt.hValid, T(512)));
        CHECK(lt.sparkle.raw == specularLobe(lt.VoR, T(32)));
        CHECK(tr.rimRaw == rimFresnel(tr.NoV, T(5)));
        for (int l = 0; l < kNumLayers; ++l) {
            CHECK(tr.layer[l] == plain.layer[l]);
        }
        CHECK(lt.diffuse.contribution == plain.layer[int(Layer::Diffuse)]);
        CHECK(lt.ocean.contribution == plain.layer[int(Layer::Ocean)]);
        CHECK(lt.glint.contribution == plain.layer[int(Layer::Glint)]);
        CHECK(lt.sparkle.contribution == plain.layer[int(Layer::Sparkle)]);
        for (int l = 0; l < kNumLayers; ++l) {
            CHECK(traced.layer[l] == plain.layer[l]);
        }
    }
}

TEMPLATE_TEST_CASE("shadePixel: the trace of a masked light keeps its raw lobes, adds nothing",
                   "[lighting][shader][trace]", float, double) {
    using T = TestType;
    ShadeInput<T> in;
    in.V = dirElevAz<T>(60.0);
    in.sparkle = T(1);
    ShadingParams p;
    p.sparkle.enabled = true;
    p.ocean.exponent = 0.0f; // constant lobes: nonzero raw values wherever H exists
    p.glint.exponent = 0.0f;
    p.sparkle.exponent = 0.0f;
    const Vec3T<T> L = dirElevAz<T>(-10.0, 180.0); // below the horizon: N.L < 0, masked
    ShadeTrace<T> tr;
    const ShadeResult<T> traced = shadeOne(in, p, L, Vec3T<T>(T(0)), &tr);
    const ShadeResult<T> plain = shadeOne(in, p, L);
    CHECK(traced.total == plain.total);
    const LightTerms<T>& lt = tr.lights[0];
    CHECK(lt.mask == T(0));
    CHECK(lt.hValid);
    for (const Term<T>* t : {&lt.ocean, &lt.glint, &lt.sparkle}) {
        CHECK(t->raw == T(1));
        CHECK_FALSE(t->added);
        CHECK(t->contribution == Vec3T<T>(T(0)));
    }
    CHECK(lt.ocean.weighted == T(0.6f) * Vec3T<T>(T(1)));
    CHECK(lt.glint.weighted == T(2.0f) * Vec3T<T>(T(1)));
    CHECK(lt.sparkle.weighted == T(3.0f) * Vec3T<T>(T(1)));
    for (Layer l : {Layer::Diffuse, Layer::Ocean, Layer::Glint, Layer::Sparkle}) {
        CHECK(plain.layer[int(l)] == Vec3T<T>(T(0)));
    }
}

TEST_CASE("shadePixel: trace keeps the first kMaxTraceLights lights", "[lighting][shader][trace]") {
    std::vector<LightSample<float>> lights(kMaxTraceLights + 3);
    for (std::size_t i = 0; i < lights.size(); ++i) {
        lights[i].L = dirElevAz<float>(10.0 + 5.0 * double(i));
    }
    ShadeTrace<float> tr;
    const ShadeResult<float> r =
        shadePixel<float>(ShadeInput<float>{}, ShadingParams{}, Vec3(0.0f), lights, &tr);
    CHECK(tr.lightCount == kMaxTraceLights + 3);
    CHECK(tr.tracedLights == kMaxTraceLights);
    CHECK(tr.lights[kMaxTraceLights - 1].L == lights[kMaxTraceLights - 1].L);
    CHECK(tr.total == r.total);
}
