#pragma once
// Last-resort safe state: while armed, std::terminate (an exception escaping a thread, a noexcept
// violation) vents every channel and drops valve_enable synchronously before aborting.

#include "rispa/daemon/hardware.hpp"

namespace rispa::daemon {

// Registers the hardware to vent from the terminate handler (null to unregister) and installs the
// handler (once).
void set_last_resort_hardware(Hardware* hardware) noexcept;

}  // namespace rispa::daemon
