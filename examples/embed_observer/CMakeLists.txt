# An out-of-tree user of cdi: builds against an installed cdi only.
#   cmake -S examples/embed_observer -B /tmp/ex -DCMAKE_PREFIX_PATH=<cdi prefix>
#   cmake --build /tmp/ex && /tmp/ex/embed_observer
cmake_minimum_required(VERSION 3.22)
project(embed_observer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(cdi 0.2 CONFIG REQUIRED)
add_executable(embed_observer main.cc)
target_link_libraries(embed_observer PRIVATE cdi::observer)
