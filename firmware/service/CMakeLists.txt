# rispa_service: telemetry queue and writer, command socket, RT set-up, sd_notify, timing statistics.
