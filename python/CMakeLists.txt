# The Python package grasplmi, assembled under build/python/grasplmi: the
# pure-Python modules copied from python/grasplmi and the extension _core.
set(PYTHON_EXECUTABLE ${GRASPLMI_PYTHON})  # Debian's python3, whatever comes first on PATH
find_package(pybind11 2.6 CONFIG REQUIRED)

set(GRASPLMI_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/grasplmi)
# NO_EXTRAS: no link-time optimization, which costs CI minutes and buys nothing
# measurable for a layer this thin.
pybind11_add_module(grasplmi_python NO_EXTRAS src/module.cpp)
set_target_properties(grasplmi_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${GRASPLMI_PYTHON_DIR})
target_link_libraries(grasplmi_python PRIVATE grasplmi)

file(GLOB GRASPLMI_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/grasplmi/*.py)
set(copied)
foreach(src ${GRASPLMI_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${GRASPLMI_PYTHON_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${GRASPLMI_PYTHON_DIR}/${name}
    DEPENDS ${src})
  list(APPEND copied ${GRASPLMI_PYTHON_DIR}/${name})
endforeach()
add_custom_target(grasplmi_python_sources ALL DEPENDS ${copied})
add_dependencies(grasplmi_python grasplmi_python_sources)
