# Tests of rispad (config, loop, state machine, faults, end to end).
