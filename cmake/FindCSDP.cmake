# Finds the CSDP semidefinite programming library (Debian: libsdp-dev) and defines CSDP::CSDP.
find_library(CSDP_LIBRARY NAMES sdp)
find_path(CSDP_INCLUDE_DIR csdp/declarations.h)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(CSDP REQUIRED_VARS CSDP_LIBRARY CSDP_INCLUDE_DIR)
if(CSDP_FOUND AND NOT TARGET CSDP::CSDP)
  find_package(LAPACK REQUIRED)
  add_library(CSDP::CSDP UNKNOWN IMPORTED)
  set_target_properties(CSDP::CSDP PROPERTIES IMPORTED_LOCATION "${CSDP_LIBRARY}"
                                              INTERFACE_INCLUDE_DIRECTORIES "${CSDP_INCLUDE_DIR}"
                                              INTERFACE_LINK_LIBRARIES LAPACK::LAPACK)
endif()
mark_as_advanced(CSDP_LIBRARY CSDP_INCLUDE_DIR)
