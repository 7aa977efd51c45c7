include(GoogleTest)
add_subdirectory(core)
add_subdirectory(catalog)
add_subdirectory(apps)
