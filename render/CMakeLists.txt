# fasp_render: OSMesa context, plotting layer on Dear ImGui draw lists, PNG output (libdeflate),
# H.264 videos (the ffmpeg program), and the paper figures / video frames that read sim's
# logs and gp's field.
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
fasp_module(render DEPS fasp_sim fasp_gp PRIVATE_DEPS PkgConfig::IMGUI PkgConfig::OSMESA PkgConfig::LIBDEFLATE Threads::Threads)
