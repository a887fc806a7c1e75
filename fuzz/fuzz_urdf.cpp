// libFuzzer target: a hand's URDF text (urdfdom's parser, then the KDL tree
// and the joint layout grasplmi builds from it). Refusal is HandModelError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "grasplmi/hand_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    (void)grasplmi::HandModel::from_urdf_string(xml);
  } catch (const grasplmi::HandModelError&) {
  }
  return 0;
}
