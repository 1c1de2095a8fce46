# Default configuration, the systemd unit and the CAN interface's systemd-networkd file, installed for the board (and packed by cpack -G DEB).
install(FILES rispa.toml sim.toml DESTINATION /etc/rispa)
install(FILES rispad.service rispa-web.service DESTINATION lib/systemd/system)
install(FILES 80-rispa-can0.network DESTINATION lib/systemd/network)
