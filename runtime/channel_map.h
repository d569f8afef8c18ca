// The channel map of a DAQ device: which board channel carries which model input or
// output, and the linear scaling between the board's units (volts, counts) and the
// model's physical value. It is read from a text file before the loop starts (parsing
// may allocate; the parsed map is plain fixed-size data the loop only reads).
//
// One channel per line, '#' starts a comment:
//   in   NAME  ai       SUBDEVICE CHANNEL RANGE AREF  GAIN OFFSET
//   in   NAME  counter  SUBDEVICE CHANNEL 0     -     GAIN OFFSET  [bits=N]
//   out  NAME  ao       SUBDEVICE CHANNEL RANGE AREF  GAIN OFFSET  [safe=VOLTS]
// AREF is ground, common, diff or other. Inputs: value = GAIN * volts (or counts) +
// OFFSET. Outputs: volts = (value - OFFSET) / GAIN, clamped to the board's range; the
// safe value (default 0 V: the MPYE valves vent both muscles) is what safeState() writes.
// A counter of `bits` width (default 32) is read as a signed two's-complement count.
// Every model input must be mapped; unmapped outputs are not written.
// Include guard, not #pragma once: generated folders carry their own copies of these
// headers, and a program built from two of them (a controller and a plant) must see one.
#ifndef PNEUMO_RUNTIME_CHANNEL_MAP_H_
#define PNEUMO_RUNTIME_CHANNEL_MAP_H_

#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace pneumo::rt {

enum class ChannelKind { AnalogIn, AnalogOut, Counter };
enum class AnalogRef { Ground = 0, Common = 1, Diff = 2, Other = 3 };

struct Channel {
  ChannelKind kind = ChannelKind::AnalogIn;
  int model = -1;  // index among the model's inputs (ai, counter) or outputs (ao)
  unsigned subdevice = 0, channel = 0, range = 0;
  AnalogRef aref = AnalogRef::Ground;
  double gain = 1.0, offset = 0.0;
  double safeVolts = 0.0;
  int counterBits = 32;
  int line = 0;
};

template <int MaxChannels>
struct ChannelMap {
  Channel channels[MaxChannels];
  int size = 0;
};

namespace detail {

inline int findName(const std::string& name, const char* const* names, int count) {
  for (int k = 0; k < count; ++k) {
    if (name == names[k]) return k;
  }
  return -1;
}

inline std::string known(const char* const* names, int count) {
  std::string list;
  for (int k = 0; k < count; ++k) list += (k ? ", " : "") + std::string(names[k]);
  return list.empty() ? "(none)" : list;
}

}  // namespace detail

// Parses `text` (from `file`, for messages) against the model's input and output names.
// Returns an empty string on success, else "file:line: error: ..." naming what to fix.
template <int MaxChannels>
std::string parseChannelMap(const std::string& text, const std::string& file,
                            const char* const* inputNames, int numInputs,
                            const char* const* outputNames, int numOutputs,
                            ChannelMap<MaxChannels>& map) {
  map.size = 0;
  std::vector<bool> inputMapped(static_cast<std::size_t>(numInputs), false);
  std::istringstream lines(text);
  std::string line;
  int lineNo = 0;
  auto fail = [&](const std::string& what) {
    return file + ":" + std::to_string(lineNo) + ": error: " + what;
  };
  while (std::getline(lines, line)) {
    ++lineNo;
    if (const std::size_t hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string s; words >> s;) w.push_back(s);
    if (w.empty()) continue;
    if (w.size() < 9) {
      return fail(
          "a channel needs 9 fields (in|out NAME ai|ao|counter SUBDEVICE CHANNEL RANGE AREF GAIN "
          "OFFSET), found " +
          std::to_string(w.size()));
    }
    if (map.size >= MaxChannels)
      return fail("more than " + std::to_string(MaxChannels) + " channels");
    Channel c;
    c.line = lineNo;
    const bool isInput = w[0] == "in";
    if (!isInput && w[0] != "out") return fail("'" + w[0] + "' must be 'in' or 'out'");
    if (w[2] == "ai")
      c.kind = ChannelKind::AnalogIn;
    else if (w[2] == "ao")
      c.kind = ChannelKind::AnalogOut;
    else if (w[2] == "counter")
      c.kind = ChannelKind::Counter;
    else
      return fail("unknown channel kind '" + w[2] + "': use ai, ao or counter");
    if (isInput == (c.kind == ChannelKind::AnalogOut)) {
      return fail(isInput ? "an input is read from an 'ai' or 'counter' channel, not 'ao'"
                          : "an output is written to an 'ao' channel");
    }
    c.model = isInput ? detail::findName(w[1], inputNames, numInputs)
                      : detail::findName(w[1], outputNames, numOutputs);
    if (c.model < 0) {
      return fail("the model has no " + std::string(isInput ? "input" : "output") + " '" + w[1] +
                  "'; its " + (isInput ? "inputs" : "outputs") + " are: " +
                  (isInput ? detail::known(inputNames, numInputs)
                           : detail::known(outputNames, numOutputs)));
    }
    try {
      std::size_t used = 0;
      auto number = [&](const std::string& s, const char* what) {
        const double v = std::stod(s, &used);
        if (used != s.size()) throw std::invalid_argument(what);
        return v;
      };
      c.subdevice = static_cast<unsigned>(number(w[3], "subdevice"));
      c.channel = static_cast<unsigned>(number(w[4], "channel"));
      c.range = static_cast<unsigned>(number(w[5], "range"));
      c.gain = number(w[7], "gain");
      c.offset = number(w[8], "offset");
      for (std::size_t k = 9; k < w.size(); ++k) {
        if (w[k].rfind("safe=", 0) == 0 && c.kind == ChannelKind::AnalogOut)
          c.safeVolts = number(w[k].substr(5), "safe");
        else if (w[k].rfind("bits=", 0) == 0 && c.kind == ChannelKind::Counter)
          c.counterBits = static_cast<int>(number(w[k].substr(5), "bits"));
        else
          return fail("unknown option '" + w[k] + "' (safe=VOLTS on ao, bits=N on counter)");
      }
    } catch (const std::exception&) {
      return fail("subdevice, channel, range, gain, offset and options must be numbers");
    }
    if (c.kind == ChannelKind::Counter) {
      if (w[6] != "-" && w[6] != "ground")
        return fail("a counter has no analog reference: write '-'");
      if (c.counterBits < 2 || c.counterBits > 32) return fail("bits must be between 2 and 32");
    } else if (w[6] == "ground")
      c.aref = AnalogRef::Ground;
    else if (w[6] == "common")
      c.aref = AnalogRef::Common;
    else if (w[6] == "diff")
      c.aref = AnalogRef::Diff;
    else if (w[6] == "other")
      c.aref = AnalogRef::Other;
    else
      return fail("unknown analog reference '" + w[6] + "': use ground, common, diff or other");
    if (c.gain == 0.0) return fail("the gain of '" + w[1] + "' is zero");
    if (isInput) {
      if (inputMapped[static_cast<std::size_t>(c.model)])
        return fail("input '" + w[1] + "' is mapped twice");
      inputMapped[static_cast<std::size_t>(c.model)] = true;
    }
    map.channels[map.size++] = c;
  }
  for (int k = 0; k < numInputs; ++k) {
    if (!inputMapped[static_cast<std::size_t>(k)]) {
      lineNo = 0;
      return file + ": error: model input '" + inputNames[k] + "' has no channel; add a line 'in " +
             inputNames[k] + " ai|counter ...'";
    }
  }
  return "";
}

// Board units to the model's value for an input channel (counts of a `bits`-wide
// counter read as signed).
inline double inputValue(const Channel& c, double boardValue) {
  return c.gain * boardValue + c.offset;
}
inline double signedCount(const Channel& c, unsigned long raw) {
  const unsigned long long modulus = 1ull << c.counterBits;
  const unsigned long long r = static_cast<unsigned long long>(raw) & (modulus - 1);
  return r >= modulus / 2 ? static_cast<double>(r) - static_cast<double>(modulus)
                          : static_cast<double>(r);
}
// The model's output value to volts, clamped to [lo, hi].
inline double outputVolts(const Channel& c, double value, double lo, double hi) {
  const double v = (value - c.offset) / c.gain;
  return v != v ? c.safeVolts : v < lo ? lo : v > hi ? hi : v;
}

}  // namespace pneumo::rt

#endif  // PNEUMO_RUNTIME_CHANNEL_MAP_H_
