# Finds libtorch for the one translation unit that loads TorchScript models
# (terp_common/src/torchscript_module.cpp). Looks in
# CMAKE_PREFIX_PATH / Torch_DIR first, then asks the Python interpreter (TERP_PYTHON, default the
# project's .venv) for torch.utils.cmake_prefix_path, so the torch wheel's libtorch is used.
set(TERP_TORCH_FOUND OFF)
if(TERP_WITH_TORCH)
  find_package(Torch QUIET)
  if(NOT Torch_FOUND)
    if(NOT TERP_PYTHON)
      if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/.venv/bin/python")
        set(TERP_PYTHON "${CMAKE_CURRENT_SOURCE_DIR}/.venv/bin/python")
      else()
        set(TERP_PYTHON python3)
      endif()
    endif()
    execute_process(
      COMMAND "${TERP_PYTHON}" -c "import torch.utils; print(torch.utils.cmake_prefix_path)"
      OUTPUT_VARIABLE _terp_torch_prefix OUTPUT_STRIP_TRAILING_WHITESPACE
      RESULT_VARIABLE _terp_torch_rc ERROR_QUIET)
    if(_terp_torch_rc EQUAL 0)
      list(APPEND CMAKE_PREFIX_PATH "${_terp_torch_prefix}")
      find_package(Torch QUIET)
    endif()
  endif()
  if(Torch_FOUND)
    set(TERP_TORCH_FOUND ON)
    message(STATUS "terp: libtorch found (${TORCH_INSTALL_PREFIX})")
  else()
    message(WARNING "terp: libtorch not found: TorchScript attention models cannot be loaded "
                    "(pass -DCMAKE_PREFIX_PATH=<torch cmake prefix> or -DTERP_PYTHON=<python>)")
  endif()
endif()
