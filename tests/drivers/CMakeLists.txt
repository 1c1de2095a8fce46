# Tests for drivers/ are added by its issue.
