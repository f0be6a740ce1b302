# Seed 003's finger rig (seed003_finger.yaml) with the MPYE-5's catalogue flow curve in place of the
# linear law: the valve's null region, which seed 003 §5.1 calls its "median dead zone" and
# answers with its flow-gain compensation's initial voltages. The curve passes 0.2 % of the
# nominal flow at 0.1 V off centre where the linear law passes 2 % (docs/plant.md "Valve flow
# curves"; softplc.plant.valve_curves). Everything else is seed003_finger.yaml's.
#   softplc experiment seed003 --plant plant/seed003_finger_catalogue.yaml --out out/seed003_catalogue
base: seed003_finger.yaml

valve:
  flow_curve: festo_mpye_2006
