# rispad (the daemon) and rispactl (its client): filled in by the firmware issue.
