# fasp_render: OSMesa context, plotting layer on Dear ImGui draw lists, PNG output (libdeflate),
# H.264 videos (the ffmpeg program), and the paper figures / video frames, drawn from the plain
# scene data of scene/scene.h (issue 14 §5): render evaluates no GP and reads no run log; it
# includes no gp header and does not list fasp_gp. fasp_sim is linked privately for one
# function only, sim::WriteFileAtomic (image.cpp), the project's one atomic write (which still
# brings gp in transitively; link the atomic write's module instead once it lives below sim).
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
fasp_module(render DEPS fasp_scene_data PRIVATE_DEPS fasp_sim PkgConfig::IMGUI PkgConfig::OSMESA PkgConfig::LIBDEFLATE Threads::Threads)
