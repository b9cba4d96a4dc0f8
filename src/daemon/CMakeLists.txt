# mbemud: configuration, event loop, wiring. Source list: sources.cmake (defines the targets).
include(sources.cmake OPTIONAL)
