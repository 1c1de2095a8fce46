# rispactl: the command-socket client.
