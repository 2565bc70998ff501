# The composition layer, above the roles: the layout every process shares (below the roles'
# cores), the whole mission's options and checks, what a run writes, and the process node.
add_subdirectory(layout)
add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(io)
add_subdirectory(record)
add_subdirectory(node)
add_subdirectory(replica)
