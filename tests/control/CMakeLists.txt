# Tests for control/ are added by its issue.
