add_subdirectory(doe)
