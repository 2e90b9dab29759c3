#include "cdi/faults/fault_plan.h"

#include <cstdio>
#include <sstream>

#include "cdi/common/config.h"

namespace cdi::faults {

using common::ConfigNode;

namespace {

const std::vector<std::string> kProcesses{"plant", "observer", "reaction"};

bool ChannelMatches(const std::string& pattern, const std::string& channel) {
  if (pattern == "*" || pattern == channel) return true;
  return channel.size() > pattern.size() && channel.compare(0, pattern.size(), pattern) == 0 &&
         channel[pattern.size()] == '_';
}

LinkFaults ReadLink(const ConfigNode& n) {
  LinkFaults f;
  f.drop = n.GetDoubleOr("drop", 0.0, 0.0, 1.0);
  if (n.Has("burst")) {
    const ConfigNode b = n.GetChild("burst");
    f.burst_enter = b.GetDouble("enter", 0.0, 1.0);
    f.burst_exit = b.GetDouble("exit", 1e-6, 1.0);
    f.burst_drop = b.GetDoubleOr("drop", 1.0, 0.0, 1.0);
    b.Finish();
  }
  f.duplicate = n.GetDoubleOr("duplicate", 0.0, 0.0, 1.0);
  f.reorder = n.GetDoubleOr("reorder", 0.0, 0.0, 1.0);
  f.reorder_hold = n.GetDoubleOr("reorder_hold", 0.005, 0.0, 10.0);
  if (n.Has("delay")) {
    const ConfigNode d = n.GetChild("delay");
    f.delay = d.GetDouble("probability", 0.0, 1.0);
    f.delay_fixed = d.GetDoubleOr("fixed", 0.0, 0.0, 10.0);
    f.delay_jitter = d.GetDoubleOr("jitter", 0.0, 0.0, 10.0);
    d.Finish();
  }
  if (n.Has("corrupt")) {
    const ConfigNode c = n.GetChild("corrupt");
    f.corrupt = c.GetDouble("probability", 0.0, 1.0);
    f.corrupt_bytes = c.GetIntOr("bytes", 1, 1, 64);
    c.Finish();
  }
  return f;
}

// cdi's channel base names (messages/channels.json, cdi/messages/channels.h; a
// test there checks this list against it): a typo in a plan's channel would
// match nothing and inject no fault without a word.
constexpr const char* kChannels[] = {"ARM_STATE",       "ARM_COMMAND",     "GROUND_TRUTH", "OBSERVER_STATUS",
                                     "COLLISION_EVENT", "REACTION_STATUS", "HEALTH",       "OPERATOR"};

bool KnownChannel(const std::string& c) {
  if (c == "*") return true;
  for (const char* b : kChannels) {
    if (c == b) return true;
  }
  for (const char* b : {"OBSERVER_STATUS_", "COLLISION_EVENT_"}) {
    if (c.size() > std::char_traits<char>::length(b) && c.rfind(b, 0) == 0) return true;
  }
  return false;
}

FaultPlan Read(const ConfigNode& root) {
  FaultPlan p;
  p.seed = static_cast<std::uint64_t>(root.GetInt("seed", 0, 2147483647));
  if (root.Has("network")) {
    for (const ConfigNode& n : root.GetChildList("network")) {
      NetworkFaultRule r;
      r.channels = n.GetStringList("channels");
      for (const std::string& c : r.channels) {
        if (!KnownChannel(c)) {
          std::string list = "*";
          for (const char* b : kChannels) list += std::string(", ") + b;
          n.Fail("channels", c, "one of {" + list + "} or OBSERVER_STATUS_<observer>, COLLISION_EVENT_<observer>");
        }
      }
      if (n.Has("receivers")) r.receivers = n.GetStringList("receivers", kProcesses);
      r.faults = ReadLink(n);
      n.Finish();
      p.network.push_back(std::move(r));
    }
  }
  if (root.Has("processes")) {
    for (const ConfigNode& n : root.GetChildList("processes")) {
      ProcessFault f;
      f.process = n.GetString("process", kProcesses);
      const std::string a = n.GetString("action", {"stall", "kill", "restart"});
      f.action = a == "stall"  ? ProcessFault::Action::kStall
                 : a == "kill" ? ProcessFault::Action::kKill
                               : ProcessFault::Action::kRestart;
      f.at = n.GetDouble("at", 0.0, 1e6);
      if (f.action == ProcessFault::Action::kStall) {
        f.duration = n.GetDouble("duration", 1e-3, 3600.0);
      } else if (n.Has("duration")) {
        n.Fail("duration", "(given)", "no duration for action '" + a + "' (only stall has one)");
      }
      n.Finish();
      p.processes.push_back(f);
    }
  }
  root.Finish();
  return p;
}

}  // namespace

LinkFaults FaultPlan::For(const std::string& process, const std::string& base_channel) const {
  LinkFaults out;
  for (const NetworkFaultRule& r : network) {
    bool receiver = r.receivers.empty();
    for (const auto& p : r.receivers) receiver = receiver || p == process;
    bool channel = false;
    for (const auto& c : r.channels) channel = channel || ChannelMatches(c, base_channel);
    if (receiver && channel) out = r.faults;
  }
  return out;
}

FaultPlan LoadFaultPlan(const std::string& path) { return Read(ConfigNode::LoadFile(path)); }

FaultPlan ParseFaultPlan(const std::string& text, const std::string& origin) {
  return Read(ConfigNode::FromString(text, origin));
}

const char* ToString(ProcessFault::Action a) {
  switch (a) {
    case ProcessFault::Action::kStall:
      return "stall";
    case ProcessFault::Action::kKill:
      return "kill";
    case ProcessFault::Action::kRestart:
      return "restart";
  }
  return "?";
}

std::string FaultPlanJson(const FaultPlan& plan) {
  std::ostringstream o;
  o.precision(17);
  auto list = [&](const std::vector<std::string>& v) {
    o << "[";
    for (std::size_t i = 0; i < v.size(); ++i) o << (i ? ", " : "") << '"' << v[i] << '"';
    o << "]";
  };
  o << "{\"seed\": " << plan.seed << ", \"network\": [";
  for (std::size_t i = 0; i < plan.network.size(); ++i) {
    const NetworkFaultRule& r = plan.network[i];
    const LinkFaults& f = r.faults;
    o << (i ? ", " : "") << "{\"channels\": ";
    list(r.channels);
    o << ", \"receivers\": ";
    list(r.receivers);
    o << ", \"drop\": " << f.drop << ", \"burst_enter\": " << f.burst_enter << ", \"burst_exit\": " << f.burst_exit
      << ", \"burst_drop\": " << f.burst_drop << ", \"duplicate\": " << f.duplicate << ", \"reorder\": " << f.reorder
      << ", \"reorder_hold\": " << f.reorder_hold << ", \"delay\": " << f.delay
      << ", \"delay_fixed\": " << f.delay_fixed << ", \"delay_jitter\": " << f.delay_jitter
      << ", \"corrupt\": " << f.corrupt << ", \"corrupt_bytes\": " << f.corrupt_bytes << "}";
  }
  o << "], \"processes\": [";
  for (std::size_t i = 0; i < plan.processes.size(); ++i) {
    const ProcessFault& f = plan.processes[i];
    o << (i ? ", " : "") << "{\"process\": \"" << f.process << "\", \"action\": \"" << ToString(f.action)
      << "\", \"at\": " << f.at << ", \"duration\": " << f.duration << "}";
  }
  o << "]}";
  return o.str();
}

}  // namespace cdi::faults
