#pragma once
// The per-period records as the control loop publishes them for subscriptions (subscriptions.hpp).

#include "rispa/daemon/telemetry_record.hpp"
#include "rispa/service/broadcast_ring.hpp"

namespace rispa::daemon {

// 256 periods: 5 s at 50 Hz, far more than the subscription thread's few milliseconds between reads.
using RecordBroadcast = service::BroadcastRing<TelemetryRecord, 256>;

}  // namespace rispa::daemon
