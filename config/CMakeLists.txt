# Default configuration and the systemd unit, installed for the board (and packed by cpack -G DEB).
install(FILES rispa.toml sim.toml DESTINATION /etc/rispa)
install(FILES rispad.service DESTINATION lib/systemd/system)
