#pragma once

#include <string>

#include <fastdds/dds/topic/TopicDescription.hpp>

#include "idl/dds/participant.hpp"
#include "idl/dds/type_support.hpp"

namespace colocate::client::detail {

// `value` in lower-case hexadecimal: a filtered topic's name that any value keeps unique.
inline std::string HexOf(const std::string& value) {
  static const char* kHex = "0123456789abcdef";
  std::string hex;
  for (unsigned char c : value) {
    hex += kHex[c >> 4];
    hex += kHex[c & 15];
  }
  return hex;
}

// The topic `topic` of type PubSubType read through the content filter `<field> = %0` with
// `value`, so the server's writer only delivers that key's samples. A value the filter cannot
// quote (it contains a quote) gets the plain topic: the caller filters reader-side anyway.
template <class PubSubType>
eprosima::fastdds::dds::TopicDescription* KeyFilteredTopic(dds::Participant& participant,
                                                           const std::string& topic,
                                                           const std::string& field,
                                                           const std::string& value) {
  eprosima::fastdds::dds::TypeSupport type = dds::TypeSupportOf<PubSubType>();
  if (value.find('\'') != std::string::npos) return participant.GetTopic(topic, type);
  return participant.GetFilteredTopic(topic + "/" + field + "=" + HexOf(value), topic, type,
                                      field + " = %0", {"'" + value + "'"});
}

}  // namespace colocate::client::detail
