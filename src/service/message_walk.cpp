#include "message_walk.hpp"

#include "decant/core/error.hpp"
#include "decant/service/client_text.hpp"

#include <google/protobuf/descriptor.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace decant::service_detail {

namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

/// The inline container model field: the one string allowed max_yaml_bytes.
constexpr const char* kYamlField = "decant.v1.ContainerRef.yaml";

class Walker {
public:
  explicit Walker(const ServiceLimits& limits) : limits_(limits) {}

  void message(const Message& m, const std::string& path) const {
    const Reflection* reflection = m.GetReflection();
    std::vector<const FieldDescriptor*> fields;
    reflection->ListFields(m, &fields);
    for (const FieldDescriptor* field : fields) {
      const std::string name = path.empty() ? field->name() : path + "." + field->name();
      if (field->is_map()) {
        map(m, *field, name);
      } else if (field->is_repeated()) {
        const int n = reflection->FieldSize(m, field);
        for (int i = 0; i < n; ++i) element(m, *field, i, name + "[" + std::to_string(i) + "]");
      } else {
        element(m, *field, -1, name);
      }
    }
  }

private:
  // One value of `field` (index -1: a singular field).
  void element(const Message& m, const FieldDescriptor& field, int index, const std::string& path) const {
    const Reflection* r = m.GetReflection();
    const bool repeated = index >= 0;
    switch (field.cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
        finite(repeated ? r->GetRepeatedDouble(m, &field, index) : r->GetDouble(m, &field), path);
        break;
      case FieldDescriptor::CPPTYPE_FLOAT:
        finite(repeated ? r->GetRepeatedFloat(m, &field, index) : r->GetFloat(m, &field), path);
        break;
      case FieldDescriptor::CPPTYPE_STRING: {
        std::string scratch;
        const std::string& text = repeated ? r->GetRepeatedStringReference(m, &field, index, &scratch)
                                           : r->GetStringReference(m, &field, &scratch);
        const std::size_t limit = field.full_name() == kYamlField ? limits_.max_yaml_bytes : limits_.max_text_bytes;
        if (text.size() > limit)
          throw InvalidArgument(path, "is " + std::to_string(text.size()) + " bytes long; at most " +
                                          std::to_string(limit) + " allowed");
        break;
      }
      case FieldDescriptor::CPPTYPE_MESSAGE:
        message(repeated ? r->GetRepeatedMessage(m, &field, index) : r->GetMessage(m, &field), path);
        break;
      default: break;  // Integers, booleans and enums have no value a walk could refuse.
    }
  }

  // A map field: entries in key order, named path["key"] (the key quoted, printable).
  void map(const Message& m, const FieldDescriptor& field, const std::string& path) const {
    const Reflection* r = m.GetReflection();
    const int n = r->FieldSize(m, &field);
    const FieldDescriptor* key = field.message_type()->map_key();
    const FieldDescriptor* value = field.message_type()->map_value();
    std::vector<std::pair<std::string, const Message*>> entries;
    entries.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const Message& entry = r->GetRepeatedMessage(m, &field, i);
      const Reflection* er = entry.GetReflection();
      std::string k = key->cpp_type() == FieldDescriptor::CPPTYPE_STRING ? er->GetString(entry, key)
                                                                        : std::to_string(i);
      if (k.size() > limits_.max_text_bytes)
        throw InvalidArgument(path, "has a key of " + std::to_string(k.size()) + " bytes; at most " +
                                        std::to_string(limits_.max_text_bytes) + " allowed");
      entries.emplace_back(std::move(k), &entry);
    }
    std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [k, entry] : entries) element(*entry, *value, -1, path + "[\"" + quotedText(k) + "\"]");
  }

  static void finite(double value, const std::string& path) {
    if (!std::isfinite(value)) throw InvalidArgument(path, "must be finite");
  }

  const ServiceLimits& limits_;
};

}  // namespace

void requireWellFormed(const Message& message, const ServiceLimits& limits) { Walker(limits).message(message, ""); }

}  // namespace decant::service_detail
