# slam: the RGB-D tracker, filled by a later issue (see README, "Architecture").
doe_add_placeholder(slam DEPS doe::core doe::filter)
