// Scene files for tests, built in one place: the smallest valid scene, and a flat height-field
// plane whose camera, size and material each test sets.
#pragma once

#include <string>

namespace sandref::test {

// The smallest valid scene, one line, with `extra` members after "version".
inline std::string minimalScene(const std::string& extra = "") {
    return R"({ "format": "sandref-scene", "version": 1, )" + extra +
           R"( "materials": { "sand": {} }, )"
           R"("meshes": [ { "heightField": {}, "material": "sand" } ] })";
}

// Camera members looking straight down at the origin from 10 m, image up = -Z.
inline constexpr const char* kTopDownCamera =
    R"("eye": [0, 10, 0], "target": [0, 0, 0], "up": [0, 0, -1])";

// One directional light straight overhead, white, intensity 1.
inline constexpr const char* kOverheadLight =
    R"([ { "type": "directional", "direction": [0, 1, 0], "color": [1, 1, 1], "intensity": 1 } ])";

// A flat (duneHeight 0, no ripple) square height field of material "sand" centred on the
// origin. Strings are JSON members spliced in as given.
struct FlatPlane {
    int width = 33, height = 33, tileSize = 16;
    std::string renderExtra;             // more "render" members, each starting with ", "
    std::string camera = kTopDownCamera; // "camera" members before fovYDeg / near / far
    double fovYDeg = 30.0, near = 0.5, far = 100.0;
    std::string lights = kOverheadLight; // the "lights" array; empty: the default sun
    std::string material = R"("albedoLinear": [1, 1, 1])"; // members of material "sand"
    double size = 20.0;                                    // metres per side
    int res = 4;                                           // cells per side
};

inline std::string flatPlaneScene(const FlatPlane& p) {
    // Fixed notation: valid JSON for the magnitudes a test scene uses.
    const auto num = [](double v) { return std::to_string(v); };
    std::string s = R"({ "format": "sandref-scene", "version": 1, "render": { "width": )" +
                    std::to_string(p.width) + R"(, "height": )" + std::to_string(p.height) +
                    R"(, "tileSize": )" + std::to_string(p.tileSize) + p.renderExtra +
                    R"( }, "camera": { )" + p.camera + R"(, "fovYDeg": )" + num(p.fovYDeg) +
                    R"(, "near": )" + num(p.near) + R"(, "far": )" + num(p.far) + " }, ";
    if (!p.lights.empty()) {
        s += R"("lights": )" + p.lights + ", ";
    }
    s += R"("materials": { "sand": { )" + p.material +
         R"( } }, "meshes": [ { "heightField": { "sizeX": )" + num(p.size) + R"(, "sizeZ": )" +
         num(p.size) + R"(, "resX": )" + std::to_string(p.res) + R"(, "resZ": )" +
         std::to_string(p.res) + R"(, "duneHeight": 0, "ripple": 0 }, "material": "sand" } ] })";
    return s;
}

} // namespace sandref::test
