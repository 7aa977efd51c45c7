# The Python module's tests (pytest under Debian's /usr/bin/python3), one ctest per file so that ctest -j runs them
# side by side. They import the module from build/python and run build/bin/starfix for the command-line twins.
set(python_tests arrays errors roundtrip cli_twin nav readme stubs)
foreach(t IN LISTS python_tests)
  add_test(NAME python.${t}
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py)
  set_tests_properties(python.${t} PROPERTIES COST 20
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;STARFIX_BIN=$<TARGET_FILE:starfix>;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1"
    LABELS python)
endforeach()
