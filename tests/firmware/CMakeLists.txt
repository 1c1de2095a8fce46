# Tests for firmware/ are added by its issue.
