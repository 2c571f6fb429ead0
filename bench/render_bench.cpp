// Renders a pbrt-v3 scene with lsc and prints timing figures:
//   bench_render_bench scene.pbrt [spp] [threads] [out.exr|.pfm|.png]
// spp <= 0 keeps the scene's sampler count.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "image/image_io.h"
#include "parser/parser.h"
#include "render/render.h"

int main(int argc, char **argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s scene.pbrt [spp] [threads] [out]\n", argv[0]);
    return 2;
  }
  try {
    auto desc = lsc::ParseFiles({argv[1]});
    lsc::RenderOptions opts;
    if (argc > 2) opts.sppOverride = std::atoi(argv[2]);
    if (argc > 3) opts.nThreads = std::atoi(argv[3]);
    lsc::RenderStats st;
    lsc::LightGroupImage img = lsc::Render(*desc, opts, &st);
    std::printf("scene %s\n%dx%d, %d light groups, %lld spp\n", argv[1], img.Width(), img.Height(), img.NumGroups(),
                (long long)img.samplesPerPixel);
    std::printf("total %.3f s (build %.3f s), %.0f camera samples/s, %lld rays (%.2f Mrays/s), peak RSS %.1f MB\n",
                st.seconds, st.buildSeconds, st.samplesPerSecond, (long long)st.rays,
                double(st.rays) / std::max(1e-9, st.seconds - st.buildSeconds) * 1e-6, double(st.peakRSSBytes) / 1e6);
    if (argc > 4) {
      lsc::Image out(img.Width(), img.Height(), 3);
      out.pixels = img.Combine();
      out.fullWidth = img.fullWidth;
      out.fullHeight = img.fullHeight;
      out.originX = img.originX;
      out.originY = img.originY;
      std::string err;
      if (!lsc::WriteImage(argv[4], out, &err)) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 1;
      }
    }
  } catch (const std::exception &e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
