# fasp_render: OSMesa context, plotting layer on Dear ImGui draw lists, PNG output (libdeflate),
# H.264 videos (the ffmpeg program), and the paper figures / video frames, drawn from the plain
# scene data of scene/scene.h: render evaluates no GP and reads no run log, so it
# neither includes nor links gp. fasp_results is linked privately for one function only,
# results::WriteFileAtomic (image.cpp), the project's one atomic write.
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
fasp_module(render DEPS fasp_scene_data PRIVATE_DEPS fasp_results PkgConfig::IMGUI PkgConfig::OSMESA PkgConfig::LIBDEFLATE Threads::Threads)

fasp_unity_build(fasp_render)
