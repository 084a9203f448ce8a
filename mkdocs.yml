site_name: hydro
site_description: Electro-hydraulic circuits declared, sized, simulated, optimised and calibrated
docs_dir: docs
strict: true
hooks:
  - docs/hooks/reference.py
exclude_docs: |
  hooks/
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - How-to:
      - Write a circuit: how-to/write-a-circuit.md
      - Calibrate on your measurements: how-to/calibrate.md
      - Optimise a design: how-to/optimise.md
      - Robustness: how-to/robustness.md
      - A whole machine: how-to/machine.md
      - Formats, FMUs and clusters: how-to/toolchain.md
      - Add a component: how-to/add-a-component.md
  - Reference:
      - Circuit format: reference/circuit-format.md
      - Components: reference/components.md
      - Command line: reference/cli.md
      - JSON outputs: reference/json-outputs.md
  - Explanation:
      - The workflow on the crane: explanation/workflow.md
      - What the crane shows: explanation/paper.md
      - Calibration worked through: explanation/calibration-study.md
      - How it works: explanation/how-it-works.md
      - The schematic: explanation/schematic.md
      - How hydro is tested: explanation/tests.md
