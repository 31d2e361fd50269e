# Components and their infrastructure: the DDS wrapper (dds/), later the runtime and the
# components themselves.
add_subdirectory(dds)
