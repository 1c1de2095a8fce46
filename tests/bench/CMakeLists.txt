# Tests for bench/ are added by its issue.
