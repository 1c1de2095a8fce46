# Tests of firmware/service and rispactl.
