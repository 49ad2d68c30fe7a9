# The Python module `sltune` (docs/python.md): build/python/sltune/ holds _core*.so beside the
# package's .py and .pyi files, so that PYTHONPATH=build/python imports it from the build tree;
# `cmake --install` puts the package into the interpreter's site-packages under the prefix.
pybind11_add_module(_core MODULE NO_EXTRAS core.cpp)
target_link_libraries(_core PRIVATE sltune)
target_compile_options(_core PRIVATE ${SLTUNE_WARNINGS})
target_compile_definitions(_core PRIVATE
  SLTUNE_PLOT_SCRIPT_SOURCE="${PROJECT_SOURCE_DIR}/tools/plot"
  SLTUNE_PLOT_SCRIPT_INSTALLED="${CMAKE_INSTALL_FULL_DATADIR}/sltune/plot")
set(package_dir ${CMAKE_BINARY_DIR}/python/sltune)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

file(GLOB package_files CONFIGURE_DEPENDS sltune/*.py sltune/*.pyi sltune/py.typed)
set(copied)
foreach(f ${package_files})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${package_dir}/${name}
                     DEPENDS ${f})
  list(APPEND copied ${package_dir}/${name})
endforeach()
add_custom_target(sltune_python ALL DEPENDS ${copied})
add_dependencies(_core sltune_python)

# Relative to the prefix, as the interpreter lays out its own (Debian: lib/python3.X/dist-packages,
# which under /usr/local is on its sys.path; elsewhere lib/python3.X/site-packages).
if(Python3_SITEARCH MATCHES "dist-packages")
  set(site dist-packages)
else()
  set(site site-packages)
endif()
set(SLTUNE_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${site}"
    CACHE STRING "Where (relative to the prefix) cmake --install puts the sltune package")
install(TARGETS _core LIBRARY DESTINATION ${SLTUNE_PYTHON_INSTALL_DIR}/sltune)
install(FILES ${package_files} DESTINATION ${SLTUNE_PYTHON_INSTALL_DIR}/sltune)

# The pytest suite, one ctest test per file (so that ctest -j runs them side by side).
if(SLTUNE_BUILD_TESTS)
  file(GLOB python_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
  foreach(t ${python_tests})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python_${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python_${name} PROPERTIES TIMEOUT 300 ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SLTUNE_CLI=$<TARGET_FILE:sltune_cli>")
  endforeach()
endif()
