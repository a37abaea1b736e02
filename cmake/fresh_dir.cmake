# cmake -DDIR=<folder> -P fresh_dir.cmake: DIR emptied and created, the
# per-test output folder of a test (its FIXTURES_SETUP).
if(NOT DIR)
  message(FATAL_ERROR "fresh_dir.cmake: DIR not set")
endif()
file(REMOVE_RECURSE "${DIR}")
file(MAKE_DIRECTORY "${DIR}")
