# Lock-step barrier: a node reports the sim time up to which it has processed its inputs.
string node                     # fully qualified node name
builtin_interfaces/Time stamp   # sim time processed
builtin_interfaces/Time clock   # the last /clock tick the node has handled (>= stamp)
