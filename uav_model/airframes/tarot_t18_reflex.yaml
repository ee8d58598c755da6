# The default vehicle (tarot_t18.yaml) with its reflex on its own motor fault report: the allocation takes
# the estimated resistance of a motor the onboard estimator reports faulty (uav_model/control.py). Fly it
# beside a risk budget: docs/vehicle.md, "Reconfiguring on a fault report".
base: tarot_t18.yaml
control:
  fault_reconfiguration: true
