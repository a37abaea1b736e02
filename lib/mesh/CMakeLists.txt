target_sources(bbfem PRIVATE mesh_io.cpp mesh_io_gmsh.cpp mesh_io_tetgen.cpp mesh_io_vtu.cpp mesh_quality.cpp tet_mesh.cpp veg_file.cpp)
