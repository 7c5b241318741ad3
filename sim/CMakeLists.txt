# sim: filled by a later issue (see README, "Architecture"). Depends on core only; sim and filter
# never include each other.
doe_add_placeholder(sim DEPS doe::core)
