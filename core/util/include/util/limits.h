// util/limits.h — the limits that every interface checks its input against (the CLI, the
// Python API, the stroke-file reader, the baker), named once so that a message, a help
// text or a stub cannot disagree with the check.
// Sizes are in pixels or texels per side; a render, a stroke view, a tangent map and a
// texture field are all images of at most kMaxImageSide × kMaxImageSide.
#pragma once

namespace microsculpt {

/// Largest image side: renders (--res, width/height), stroke views, tangent maps (bake
/// --size, Scene.save texture_size).
constexpr int kMaxImageSide = 32768;

/// Largest image read (a texture, a mask, an environment map, any format): at most
/// kMaxReadImageSide per side and kMaxReadImagePixels texels. Larger than kMaxImageSide:
/// assets may carry a texture bigger than anything microsculpt writes.
constexpr int kMaxReadImageSide = 65536;
constexpr long long kMaxReadImagePixels = 1LL << 31;

/// Largest worker-thread count any call accepts (`--threads`, Python `threads=`); 0 means
/// all cores.
constexpr int kMaxThreads = 1024;

}  // namespace microsculpt
