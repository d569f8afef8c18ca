// A Device backed by a Comedi DAQ board (Linux), such as the NI PCI-6025E of the
// seed's rig: analog inputs for the pressure and force sensors, a counter for the
// encoder, analog outputs for the valve voltages. Channels and scaling come from a
// ChannelMap (runtime/channel_map.h). Compiled only where comedilib is installed
// (PNEUMO_HAVE_COMEDI, set by the generated CMakeLists.txt when it finds libcomedi).
// open() prepares everything (ranges, maxdata); read(), write() and safeState() then
// call comedi_data_read/comedi_data_write only: no allocation, no locks.
// Include guard, not #pragma once: generated folders carry their own copies of these
// headers, and a program built from two of them (a controller and a plant) must see one.
#ifndef PNEUMO_RUNTIME_COMEDI_DEVICE_H_
#define PNEUMO_RUNTIME_COMEDI_DEVICE_H_

#include <comedilib.h>

#include <string>

#include "runtime/channel_map.h"
#include "runtime/device.h"

namespace pneumo::rt {

template <int NIn, int NOut, int MaxChannels = 32>
class ComediDevice final : public Device {
 public:
  ~ComediDevice() override {
    if (dev_) comedi_close(dev_);
  }

  // Opens `path` (e.g. /dev/comedi0) with a parsed channel map; "" on success, else
  // a message naming the channel (map line) and comedilib's reason.
  std::string open(const std::string& path, const ChannelMap<MaxChannels>& map) {
    map_ = map;
    comedi_set_global_oor_behavior(COMEDI_OOR_NUMBER);
    dev_ = comedi_open(path.c_str());
    if (!dev_)
      return "cannot open the Comedi device '" + path + "': " + comedi_strerror(comedi_errno());
    for (int k = 0; k < map_.size; ++k) {
      const Channel& c = map_.channels[k];
      const std::string where = "channel map line " + std::to_string(c.line) + ": ";
      const int type = comedi_get_subdevice_type(dev_, c.subdevice);
      const int want = c.kind == ChannelKind::AnalogIn    ? COMEDI_SUBD_AI
                       : c.kind == ChannelKind::AnalogOut ? COMEDI_SUBD_AO
                                                          : COMEDI_SUBD_COUNTER;
      if (type < 0)
        return where + "no subdevice " + std::to_string(c.subdevice) + " on '" + path + "'";
      if (type != want)
        return where + "subdevice " + std::to_string(c.subdevice) + " is not of the channel's kind";
      maxdata_[k] = comedi_get_maxdata(dev_, c.subdevice, c.channel);
      if (maxdata_[k] == 0)
        return where + "no channel " + std::to_string(c.channel) + " on subdevice " +
               std::to_string(c.subdevice);
      if (c.kind != ChannelKind::Counter) {
        range_[k] = comedi_get_range(dev_, c.subdevice, c.channel, c.range);
        if (!range_[k]) return where + "no range " + std::to_string(c.range) + " on this channel";
      }
    }
    return "";
  }

  int numInputs() const override { return NIn; }
  int numOutputs() const override { return NOut; }

  bool read(double* inputs) override {
    bool ok = true;
    for (int k = 0; k < map_.size; ++k) {
      const Channel& c = map_.channels[k];
      if (c.kind == ChannelKind::AnalogOut) continue;
      lsampl_t raw = 0;
      if (comedi_data_read(dev_, c.subdevice, c.channel, c.range, static_cast<unsigned>(c.aref),
                           &raw) < 0) {
        ok = false;
        continue;
      }
      const double board = c.kind == ChannelKind::Counter
                               ? signedCount(c, raw)
                               : comedi_to_phys(raw, range_[k], maxdata_[k]);
      inputs[c.model] = inputValue(c, board);
    }
    return ok;
  }

  bool write(const double* outputs) override {
    bool ok = true;
    for (int k = 0; k < map_.size; ++k) {
      const Channel& c = map_.channels[k];
      if (c.kind != ChannelKind::AnalogOut) continue;
      ok = put(k, outputVolts(c, outputs[c.model], range_[k]->min, range_[k]->max)) && ok;
    }
    return ok;
  }

  void safeState() override {
    for (int k = 0; k < map_.size; ++k) {
      if (map_.channels[k].kind == ChannelKind::AnalogOut) put(k, map_.channels[k].safeVolts);
    }
  }

 private:
  bool put(int k, double volts) {
    const Channel& c = map_.channels[k];
    const lsampl_t raw = comedi_from_phys(volts, range_[k], maxdata_[k]);
    return comedi_data_write(dev_, c.subdevice, c.channel, c.range, static_cast<unsigned>(c.aref),
                             raw) >= 0;
  }

  comedi_t* dev_ = nullptr;
  ChannelMap<MaxChannels> map_;
  comedi_range* range_[MaxChannels] = {};
  lsampl_t maxdata_[MaxChannels] = {};
};

}  // namespace pneumo::rt

#endif  // PNEUMO_RUNTIME_COMEDI_DEVICE_H_
