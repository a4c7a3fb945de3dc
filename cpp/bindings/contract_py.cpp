// Python bindings of the wire contract's names: common/channels.hpp (each stream's default
// channel and publisher) and the authenticated bus's trailer (daemon/message_auth.hpp; its
// constants only: the module links neither LCM nor libsodium).
#include "bindings.hpp"
#include "dvf_rt/common/channels.hpp"
#include "dvf_rt/common/confidence.hpp"
#include "dvf_rt/daemon/message_auth.hpp"

namespace dvf_rt {

namespace py = pybind11;

void bind_contract(py::module_& m) {
  py::dict channels;
  for (const StreamChannel& s : kDaemonChannels) {
    channels[s.stream] = py::make_tuple(s.channel, kRoleNames[static_cast<int>(s.publisher)]);
  }
  for (const StreamChannel& s : kPeerChannels) {
    channels[s.stream] = py::make_tuple(s.channel, kRoleNames[static_cast<int>(s.publisher)]);
  }
  m.attr("CHANNELS") = channels;
  m.attr("DAEMON_STREAMS") = [] {
    py::list keys;
    for (const StreamChannel& s : kDaemonChannels) keys.append(s.stream);
    return py::tuple(keys);
  }();
  py::list roles;
  for (const char* r : kRoleNames) roles.append(r);
  m.attr("ROLES") = py::tuple(roles);
  py::list fields;
  for (const TrailerField& f : kTrailerFields) fields.append(py::make_tuple(f.name, f.bytes));
  m.attr("AUTH_TRAILER") = py::dict(py::arg("magic") = py::bytes(kTrailerMagic, 4),
                                    py::arg("fields") = py::tuple(fields));
  py::dict confidence;  // environment_t's confidence bits: name -> (bit, meaning, distrusted)
  for (const ConfidenceBit& b : kConfidenceBits) {
    confidence[b.name] = py::make_tuple(b.bit, b.meaning, b.distrusted);
  }
  m.attr("CONFIDENCE") = confidence;
  py::list refusals;
  for (const char* r : kAuthRefusalNames) refusals.append(r);
  m.attr("AUTH_REFUSALS") = py::tuple(refusals);
}

}  // namespace dvf_rt
