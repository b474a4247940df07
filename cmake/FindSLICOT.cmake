# Finds SLICOT, the Fortran library of control-theory routines (Debian: libslicot-dev; no header:
# callers declare the routines they use) and defines SLICOT::SLICOT.
find_library(SLICOT_LIBRARY NAMES slicot)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(SLICOT REQUIRED_VARS SLICOT_LIBRARY)
if(SLICOT_FOUND AND NOT TARGET SLICOT::SLICOT)
  find_package(LAPACK REQUIRED)
  add_library(SLICOT::SLICOT UNKNOWN IMPORTED)
  set(_slicot_links LAPACK::LAPACK)
  # A static libslicot.a does not carry its Fortran run-time (the shared one lists it as needed).
  if(SLICOT_LIBRARY MATCHES "\\.a$")
    find_library(SLICOT_GFORTRAN_LIBRARY NAMES gfortran libgfortran.so.5)
    if(SLICOT_GFORTRAN_LIBRARY)
      list(APPEND _slicot_links ${SLICOT_GFORTRAN_LIBRARY})
    endif()
  endif()
  set_target_properties(SLICOT::SLICOT PROPERTIES IMPORTED_LOCATION "${SLICOT_LIBRARY}"
                                                  INTERFACE_LINK_LIBRARIES "${_slicot_links}")
  unset(_slicot_links)
endif()
mark_as_advanced(SLICOT_LIBRARY SLICOT_GFORTRAN_LIBRARY)
