target_sources(bbfem PRIVATE atomic_file.cpp checkpoint.cpp vtu_writer.cpp)
