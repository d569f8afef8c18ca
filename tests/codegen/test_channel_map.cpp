// The DAQ channel map (runtime/channel_map.h): parsing, messages, scaling.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "runtime/channel_map.h"

namespace {

using pneumo::rt::ChannelKind;
using pneumo::rt::ChannelMap;
using pneumo::rt::parseChannelMap;

const char* const kInputs[] = {"rig.theta_meas", "rig.pF_meas", "rig.pE_meas"};
const char* const kOutputs[] = {"ctrl.uF", "ctrl.uE"};

std::string parse(const std::string& text, ChannelMap<8>& map) {
  return parseChannelMap(text, "rig.map", kInputs, 3, kOutputs, 2, map);
}

// The seed's rig on a PCI-6025E: a 17-bit encoder on counter 0, two pressure sensors
// (0-10 V for 0-10 bar gauge, plus 1 bar atmosphere), two valve outputs.
const std::string kRigMap =
    "# knee rig on a PCI-6025E\n"
    "in  rig.theta_meas counter 4 0 0 -      4.7936899621426287e-05 0 bits=24\n"
    "in  rig.pF_meas    ai      0 0 0 diff   1e5 1.01325e5\n"
    "in  rig.pE_meas    ai      0 1 0 diff   1e5 1.01325e5   # extensor\n"
    "out ctrl.uF        ao      1 0 0 ground 1 0 safe=0\n"
    "out ctrl.uE        ao      1 1 0 ground 1 0\n";

TEST(ChannelMap, ParsesTheRigMap) {
  ChannelMap<8> map;
  ASSERT_EQ(parse(kRigMap, map), "");
  ASSERT_EQ(map.size, 5);
  EXPECT_EQ(map.channels[0].kind, ChannelKind::Counter);
  EXPECT_EQ(map.channels[0].subdevice, 4u);
  EXPECT_EQ(map.channels[0].counterBits, 24);
  EXPECT_EQ(map.channels[2].model, 2);
  EXPECT_EQ(map.channels[2].channel, 1u);
  EXPECT_EQ(map.channels[2].aref, pneumo::rt::AnalogRef::Diff);
  EXPECT_EQ(map.channels[4].kind, ChannelKind::AnalogOut);
  EXPECT_EQ(map.channels[4].model, 1);
  EXPECT_EQ(map.channels[4].line, 6);
}

// Scaling: a 17-bit encoder's counts to radians (2 pi / 2^17 per count), a signed
// 24-bit counter that went below zero, a sensor's volts to pascal, and output clamping.
TEST(ChannelMap, ScalesCountsVoltsAndClampsOutputs) {
  ChannelMap<8> map;
  ASSERT_EQ(parse(kRigMap, map), "");
  const auto& enc = map.channels[0];
  EXPECT_NEAR(pneumo::rt::inputValue(enc, pneumo::rt::signedCount(enc, 32768)), M_PI / 2, 1e-12);
  EXPECT_NEAR(pneumo::rt::inputValue(enc, pneumo::rt::signedCount(enc, (1ul << 24) - 32768)),
              -M_PI / 2, 1e-12);
  EXPECT_DOUBLE_EQ(pneumo::rt::inputValue(map.channels[1], 5.0), 6.01325e5);
  EXPECT_DOUBLE_EQ(pneumo::rt::outputVolts(map.channels[3], 7.5, 0.0, 10.0), 7.5);
  EXPECT_DOUBLE_EQ(pneumo::rt::outputVolts(map.channels[3], 12.0, 0.0, 10.0), 10.0);
  EXPECT_DOUBLE_EQ(pneumo::rt::outputVolts(map.channels[3], -1.0, 0.0, 10.0), 0.0);
  // A NaN command writes the safe value, never a NaN.
  EXPECT_DOUBLE_EQ(pneumo::rt::outputVolts(map.channels[3], std::nan(""), 0.0, 10.0), 0.0);
}

TEST(ChannelMap, BadMapsNameTheLineAndTheFix) {
  ChannelMap<8> map;
  EXPECT_EQ(parse("in rig.theta ai 0 0 0 ground 1 0\n", map),
            "rig.map:1: error: the model has no input 'rig.theta'; its inputs are: rig.theta_meas, "
            "rig.pF_meas, "
            "rig.pE_meas");
  EXPECT_EQ(parse("\nin rig.theta_meas adc 0 0 0 ground 1 0\n", map),
            "rig.map:2: error: unknown channel kind 'adc': use ai, ao or counter");
  EXPECT_EQ(parse("out ctrl.uF ai 0 0 0 ground 1 0\n", map),
            "rig.map:1: error: an output is written to an 'ao' channel");
  EXPECT_EQ(parse("in rig.pF_meas ai 0 0 0 ground\n", map),
            "rig.map:1: error: a channel needs 9 fields (in|out NAME ai|ao|counter SUBDEVICE "
            "CHANNEL RANGE AREF GAIN "
            "OFFSET), found 7");
  EXPECT_EQ(
      parse("in rig.pF_meas ai 0 x 0 ground 1 0\n", map),
      "rig.map:1: error: subdevice, channel, range, gain, offset and options must be numbers");
  EXPECT_EQ(
      parse("in rig.pF_meas ai 0 0 0 earth 1 0\n", map),
      "rig.map:1: error: unknown analog reference 'earth': use ground, common, diff or other");
  EXPECT_EQ(parse("out ctrl.uF ao 1 0 0 ground 0 0\n", map),
            "rig.map:1: error: the gain of 'ctrl.uF' is zero");
  EXPECT_EQ(parse(kRigMap + "in rig.pF_meas ai 0 2 0 diff 1 0\n", map),
            "rig.map:7: error: input 'rig.pF_meas' is mapped twice");
  EXPECT_EQ(parse("in rig.theta_meas counter 4 0 0 - 1 0\nin rig.pF_meas ai 0 0 0 diff 1 0\n", map),
            "rig.map: error: model input 'rig.pE_meas' has no channel; add a line 'in rig.pE_meas "
            "ai|counter ...'");
}

}  // namespace
