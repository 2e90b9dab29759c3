#include "cdi/observer/observer_config.h"

#include "cdi/common/config.h"

namespace cdi {

ObserverConfig LoadObserverConfig(const std::string& path, int n) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  ObserverConfig c;
  c.name = root.GetString("name");
  const std::string kind = root.GetString("kind", {"first_order", "second_order"});
  if (kind == "first_order") {
    c.gains.kind = ObserverKind::kFirstOrder;
    c.gains.k1 = root.GetVector("k_o", n, 1e-6, 1e6);
    c.gains.k2 = c.gains.k3 = JointVector::Zero(n);
  } else {
    c.gains.kind = ObserverKind::kSecondOrder;
    c.gains.k1 = root.GetVector("k1", n, 0.0, 1e6);
    c.gains.k2 = root.GetVector("k2", n, 1e-6, 1e12);
    c.gains.k3 = root.GetVector("k3", n, 0.0, 1e6);
  }
  c.friction_compensation = root.GetBool("friction_compensation");
  c.model_mass_scale = root.GetDouble("model_mass_scale", 0.5, 2.0);
  root.Finish();
  return c;
}

}  // namespace cdi
