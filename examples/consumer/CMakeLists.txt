# An example consumer of the installed silodem package: find_package(silodem) and link silodem::silodem; C++ only
# (the package needs no other language enabled; tests/install/install_consumer.sh checks it).
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<install prefix> && cmake --build build-consumer
cmake_minimum_required(VERSION 3.20)
project(silodem_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(silodem REQUIRED)
add_executable(silodem_consumer main.cpp)
target_link_libraries(silodem_consumer PRIVATE silodem::silodem)
