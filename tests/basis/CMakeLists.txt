# One GoogleTest executable per unit: tests/basis/NAME_test.cc tests basis/NAME.{h,cc}.
file(GLOB WAVEFIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${WAVEFIT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  wavefit_add_test(basis_${name} SOURCES ${src} DEPS wavefit::basis)
endforeach()

if(TARGET wavefit)
  # The command-line tests run build/bin/wavefit.
  add_dependencies(basis_basis_command_test wavefit)
  # Cross-check of `wavefit basis --matrix=P|Q|G` against the independent numpy implementation
  # tools/scripts/basis_reference.py, degrees 1-5 and levels 0-10, to 1e-9 (Q columns up to sign).
  # Debian's python3 has python3-numpy (tools/setup.sh); another python3 first on PATH may not.
  find_program(WAVEFIT_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT WAVEFIT_PYTHON3)
    find_program(WAVEFIT_PYTHON3 NAMES python3)
  endif()
  set(WAVEFIT_PYTHON3_NUMPY 1)
  if(WAVEFIT_PYTHON3)
    execute_process(COMMAND ${WAVEFIT_PYTHON3} -c "import numpy"
      RESULT_VARIABLE WAVEFIT_PYTHON3_NUMPY OUTPUT_QUIET ERROR_QUIET)
  endif()
  if(WAVEFIT_PYTHON3_NUMPY EQUAL 0)
    add_test(NAME basis_python_cross_check
      COMMAND ${WAVEFIT_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/scripts/basis_reference.py
              --wavefit=$<TARGET_FILE:wavefit> --max-level=10 --tolerance=1e-9)
    set_tests_properties(basis_python_cross_check PROPERTIES TIMEOUT 600)
  else()
    message(WARNING "python3 with numpy not found: basis_python_cross_check is not registered "
                    "(install python3-numpy)")
  endif()
endif()
