target_sources(bbfem_scene PRIVATE scene.cpp)
