target_sources(bbfem PRIVATE atomic_file.cpp vtu_writer.cpp)
