// Micro-benchmark of shadePixel<float> (default layers, one light) and of the Compose pass.
// Built with the project (target bench_lighting); run it on an otherwise idle core:
//   taskset -c 0 build/release/bench_lighting
#include <time.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include <tbb/global_control.h>

#include "sandref/passes/post.h"
#include "sandref/shading/compose.h"
#include "sandref/shading/detail/shade_pixel.h"

using namespace sandref;

namespace {

// CPU time of this thread in ns: excludes time the thread waited for a busy, shared machine.
double threadCpuNs() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e9 + double(ts.tv_nsec);
}

} // namespace

int main() {
    constexpr std::size_t kPixels = 2'000'000;
    std::mt19937 rng(1234);
    std::normal_distribution<float> n(0.0f, 1.0f);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<ShadeInput<float>> inputs(kPixels);
    for (ShadeInput<float>& in : inputs) {
        in.N = safeNormalize(Vec3(n(rng), std::abs(n(rng)) + 0.5f, n(rng)), Vec3(0, 1, 0));
        in.V = safeNormalize(Vec3(n(rng), std::abs(n(rng)), n(rng)), Vec3(0, 1, 0));
        in.albedo = Vec3(u(rng), u(rng), u(rng));
        in.roughness = u(rng);
    }
    const ShadingParams params; // defaults: contrast diffuse, ocean, glint, rim; no sparkle
    // Resolved once, as the lighting pass resolves each material once per frame.
    const MaterialTerms<float> terms = materialTerms<float>(params);
    const std::array<LightSample<float>, 1> sun{
        LightSample<float>{Vec3(0.0f, 0.4226183f, -0.9063078f), Vec3(1.0f, 0.95f, 0.85f)}};

    Vec3 sink(0.0f);
    double best = 1e30;
    for (int rep = 0; rep < 5; ++rep) {
        const double t0 = threadCpuNs();
        for (const ShadeInput<float>& in : inputs) {
            sink += shadePixel<float>(in, terms, Vec3(0.0f), sun).total;
        }
        best = std::min(best, threadCpuNs() - t0);
    }
    std::printf("shadePixel<float>: %.2f ns/pixel thread CPU time (best of 5, %zu pixels)\n",
                best / double(kPixels), kPixels);
    // The same evaluations on 16K inputs that stay in cache: the arithmetic alone.
    constexpr std::size_t kHot = 16384;
    best = 1e30;
    for (int rep = 0; rep < 5; ++rep) {
        const double t0 = threadCpuNs();
        for (std::size_t k = 0; k < kPixels; ++k) {
            sink += shadePixel<float>(inputs[k % kHot], terms, Vec3(0.0f), sun).total;
        }
        best = std::min(best, threadCpuNs() - t0);
    }
    std::printf("shadePixel<float>, cache-resident inputs: %.2f ns/pixel\n",
                best / double(kPixels));
    {
        volatile float base = 0.01f;
        float s = 0.0f;
        const double t0 = threadCpuNs();
        for (int i = 0; i < 2000000; ++i) {
            s += std::exp2(-float(i % 1000) * base) + std::log2(1.0f + float(i % 777) * base);
        }
        std::printf("calibration: one exp2f + one log2f = %.2f ns (%g)\n",
                    (threadCpuNs() - t0) / 2e6, double(s));
    }

    const int w = 1280, h = 720;
    std::vector<float> img(std::size_t(w) * std::size_t(h) * 3), out(img.size());
    for (float& v : img) {
        v = 4.0f * u(rng);
    }
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    ComposeParams cp;
    for (bool bloom : {false, true}) {
        cp.bloom.enabled = bloom;
        const auto t0 = std::chrono::steady_clock::now();
        postProcess(cp, w, h, img.data(), out.data());
        const auto t1 = std::chrono::steady_clock::now();
        std::printf("postProcess 1280x720, bloom %s, 1 thread: %.1f ms\n", bloom ? "on " : "off",
                    std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::printf("(checksum %g %g)\n", double(sink.x), double(out[12345]));
    return 0;
}
