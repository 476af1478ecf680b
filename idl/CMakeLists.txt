# The idlc output is compiled once, into one static library. idlc_generate makes an INTERFACE
# target whose generated .c would be compiled into (and duplicate symbols in) every consumer, so
# we take its sources and build them here instead of linking the INTERFACE target anywhere.
idlc_generate(TARGET phm_idl_gen FILES phm.idl DEFAULT_EXTENSIBILITY final)
get_target_property(_phm_idl_sources phm_idl_gen INTERFACE_SOURCES)
add_library(phm_idl STATIC ${_phm_idl_sources})
target_include_directories(phm_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(phm_idl PUBLIC CycloneDDS::ddsc)
set_target_properties(phm_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Generated C: the C++ warnings of the project do not apply.
target_compile_options(phm_idl PRIVATE -w)
