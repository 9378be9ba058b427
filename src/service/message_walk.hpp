#pragma once
// The field-by-field check every request passes before it is decoded (issue 21 §3): whatever the
// call does with a field, every number in the message must be finite and every string within the
// limits, so that a field a call ignores cannot carry a NaN or a megabyte past the server.

#include "decant/service/service_config.hpp"

#include <google/protobuf/message.h>

namespace decant::service_detail {

/// Walks every set field of `message` (in field-number order, map entries by key) and throws
/// InvalidArgument naming the first bad one by its path ("situation.base_pose.position.x",
/// "polygon[2].y", "options.parameters[\"sigma0\"]"): a non-finite double or float, a string longer
/// than limits.max_text_bytes (limits.max_yaml_bytes for ContainerRef.yaml).
void requireWellFormed(const google::protobuf::Message& message, const ServiceLimits& limits);

}  // namespace decant::service_detail
