// One lookup's level choice in scalar code (texture/level_choice.h).
#include "sandref/texture/level_choice.h"

#include <algorithm>
#include <cmath>

#include "sampler_common.h"

namespace sandref {

LevelChoice chooseLevel(const Texture& tex, const SamplerDesc& s, Vec2 duvdx, Vec2 duvdy) noexcept {
    LevelChoice c;
    if (tex.levels.empty()) {
        return c;
    }
    c.lod = computeLod(tex, s, duvdx, duvdy);
    c.ratio = c.lod.rhoMax / c.lod.rhoMin;
    const detail::PickedLevels<float> p =
        detail::pickLevels(c.lod.lambda, static_cast<int>(tex.levels.size()), s.mipFractionBits);
    c.level = p.level;
    c.fraction = p.weight;
    return c;
}

TexelIndex texelAt(const Texture& tex, const SamplerDesc& s, int level, Vec2 uv) noexcept {
    TexelIndex t;
    if (tex.levels.empty()) {
        return t;
    }
    if (s.filter == Filter::NearestLod0) {
        const TextureLevel& lv = tex.levels[0];
        const float fu = uv.x - std::floor(uv.x);
        const float fv = uv.y - std::floor(uv.y);
        t.ix = std::clamp(detail::floorToInt(fu * static_cast<float>(lv.width)), 0, lv.width - 1);
        t.iy = std::clamp(detail::floorToInt(fv * static_cast<float>(lv.height)), 0, lv.height - 1);
        return t;
    }
    t.level = std::clamp(level, 0, static_cast<int>(tex.levels.size()) - 1);
    const detail::LevelRef L = detail::levelRef(tex.levels[static_cast<std::size_t>(t.level)]);
    t.ix = detail::wrapIndex(detail::floorToInt(uv.x * L.fw), L.w, L.pow2W, s.wrapU);
    t.iy = detail::wrapIndex(detail::floorToInt(uv.y * L.fh), L.h, L.pow2H, s.wrapV);
    return t;
}

} // namespace sandref
