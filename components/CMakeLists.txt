# Components and their infrastructure: the DDS wrapper (dds/), DDS Security keystores
# (security/), serial lines and pseudo-terminals (serial/), core <-> DDS samples
# (messages/), the component runtime (runtime/: lifecycle, parameters, registry,
# container), the components themselves (components/)
# and the container executable.
add_subdirectory(security)
add_subdirectory(dds)
add_subdirectory(serial)
add_subdirectory(messages)
add_subdirectory(runtime)
add_subdirectory(web)
add_subdirectory(components)
add_subdirectory(container)
