#pragma once
/// geometry::Pose <-> msg::Pose, the one pair every service and tool uses: the quaternion normalized and
/// with w >= 0 on the way out, normalized on the way in.

#include "geometry/camera.hpp"
#include "transport/messages.hpp"

namespace daisy::runtime {

msg::Pose toMessage(const geometry::Pose& T);
geometry::Pose toPose(const msg::Pose& pose);

}  // namespace daisy::runtime
