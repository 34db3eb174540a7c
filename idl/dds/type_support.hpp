#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>

#include <fastdds/dds/topic/TypeSupport.hpp>

namespace colocate::dds {

// A fastddsgen-generated PubSubType whose instance handles depend on the key alone.
//
// Why: the generated getKey (fastddsgen for Fast DDS 2.9) serialises the sample's key fields
// into a buffer the type keeps from call to call and hashes the serialised bytes, alignment
// padding included. Fast CDR skips padding without writing it, so the padding keeps whatever
// the previous key left there: UserProfile (user "alice", application "") hashes differently
// after ("", "viewer") was written than after ("bob", ""), because the 2 padding bytes after
// "alice\0" hold the end of "viewer"'s length. A KEEP_LAST 1 writer then holds two samples of
// one key under two handles, and a late-joining reader receives the superseded one too
// (tests/idl/dds/topics_test StableKeyPubSubTypeTest, pubsub_test
// ALateJoinerGetsOneSamplePerKeyWhateverTheOrderOfWrites). Zeroing the buffer before every
// getKey makes the padding, and so the handle, a function of the key.
// Invariant: for two samples with equal key fields, getKey gives equal handles.
template <class Base>
class StableKeyPubSubType : public Base {
 public:
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5 = false) override {
    if (this->m_keyBuffer != nullptr) std::memset(this->m_keyBuffer, 0, KeyBufferBytes());
    return Base::getKey(data, handle, force_md5);
  }

 private:
  // The size the generated constructor allocates: the key's largest serialised size, at least
  // the 16 bytes of a handle.
  static std::size_t KeyBufferBytes() {
    return std::max<std::size_t>(Base::type::getKeyMaxCdrSerializedSize(), 16);
  }
};

// The TypeSupport every Colocate endpoint registers its topic with (the first registration of
// a type name on a participant is the one its writers and readers use, so every site that may
// register one must use this).
template <class PubSubType>
eprosima::fastdds::dds::TypeSupport TypeSupportOf() {
  return eprosima::fastdds::dds::TypeSupport(new StableKeyPubSubType<PubSubType>());
}

}  // namespace colocate::dds
