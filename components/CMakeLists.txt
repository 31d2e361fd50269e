# Components and their infrastructure: the DDS wrapper (dds/), the component runtime
# (runtime/: lifecycle, parameters, registry); the components themselves come next.
add_subdirectory(dds)
add_subdirectory(runtime)
