# The wheel's compiled part (scikit-build-core runs this): the default machine's C library, named
# by the hash of its sources so that the package finds it only when it matches them, and its four
# FMUs (controller and plant, FMI 2 and 3), both installed into gantrytau/prebuilt/.
# A machine folder of your own (`gantrytau generate`) has a CMakeLists.txt of its own.
cmake_minimum_required(VERSION 3.16)
project(gantrytau_wheel LANGUAGES C)

find_package(Python COMPONENTS Interpreter REQUIRED)
set(PREBUILD ${CMAKE_CURRENT_SOURCE_DIR}/packaging/prebuild.py)
execute_process(COMMAND ${Python_EXECUTABLE} ${PREBUILD} identity
                OUTPUT_VARIABLE GANTRYTAU_IDENTITY RESULT_VARIABLE identity_failed)
if(identity_failed)
  message(FATAL_ERROR "packaging/prebuild.py identity failed")
endif()

# the translation units (gantrytau/machine/machine.py's RUNTIME_SOURCES; gantrytau.c includes its
# parts, runtime/c/*.inc and gantrytau_internal.h), and all they include
set(GANTRYTAU_SOURCES runtime/c/gantrytau.c runtime/c/gantrytau_path.c runtime/c/gantrytau_batch.c)
file(GLOB GANTRYTAU_PARTS CONFIGURE_DEPENDS runtime/c/*.inc runtime/c/*.h)
set(GANTRYTAU_HEADERS generated/c/gantrytau.h generated/c/gantrytau_path.h generated/c/gantrytau_batch.h
                      generated/c/gantrytau_kernels.h ${GANTRYTAU_PARTS})
# The flags that decide what the library computes: runtime/c/cflags.txt, the one list every
# build of the library takes (its lines that begin with "-"). C_EXTENSIONS OFF, so that CMake's
# own -std is c99 as well, not gnu99 (in which gcc fuses multiply-adds).
set(GANTRYTAU_CFLAGS_FILE ${CMAKE_CURRENT_SOURCE_DIR}/runtime/c/cflags.txt)
file(STRINGS ${GANTRYTAU_CFLAGS_FILE} GANTRYTAU_CFLAGS REGEX "^-")
# configure again when a source or the flags change: the library's name is their hash
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${GANTRYTAU_SOURCES} ${GANTRYTAU_HEADERS}
             ${GANTRYTAU_CFLAGS_FILE})

add_library(gantrytau_default SHARED ${GANTRYTAU_SOURCES})
set_target_properties(gantrytau_default PROPERTIES OUTPUT_NAME gantrytau-${GANTRYTAU_IDENTITY} PREFIX lib
                      C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_include_directories(gantrytau_default PRIVATE generated/c)
target_compile_options(gantrytau_default PRIVATE ${GANTRYTAU_CFLAGS} -Wall -Wextra -Werror)
set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)
target_link_libraries(gantrytau_default PRIVATE Threads::Threads)
find_library(MATH_LIBRARY m)
if(MATH_LIBRARY)
  target_link_libraries(gantrytau_default PRIVATE ${MATH_LIBRARY})
endif()
install(TARGETS gantrytau_default LIBRARY DESTINATION gantrytau/prebuilt)

set(FMU_DIR ${CMAKE_CURRENT_BINARY_DIR}/fmu)
set(FMU_NAMES GantryTauController-fmi2.fmu GantryTauController-fmi3.fmu GantryTauPlant-fmi2.fmu
              GantryTauPlant-fmi3.fmu GantryTauDynamicPlant-fmi2.fmu GantryTauDynamicPlant-fmi3.fmu)
list(TRANSFORM FMU_NAMES PREPEND ${FMU_DIR}/ OUTPUT_VARIABLE FMU_FILES)
file(GLOB_RECURSE FMU_INPUTS CONFIGURE_DEPENDS gantrytau/*.py fmu/c/*.c fmu/c/*.h templates/fmu/*.jinja paths/*.toml
     geometry/*.toml generated/geometry.toml)
add_custom_command(OUTPUT ${FMU_FILES}
                   COMMAND ${CMAKE_COMMAND} -E env CC=${CMAKE_C_COMPILER} ${Python_EXECUTABLE} ${PREBUILD} fmus ${FMU_DIR}
                   DEPENDS ${FMU_INPUTS} ${GANTRYTAU_SOURCES} ${GANTRYTAU_HEADERS} ${GANTRYTAU_CFLAGS_FILE} ${PREBUILD}
                   COMMENT "the default machine's FMUs" VERBATIM)
add_custom_target(default_fmus ALL DEPENDS ${FMU_FILES})
install(FILES ${FMU_FILES} DESTINATION gantrytau/prebuilt/fmu)
