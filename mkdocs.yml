# The documentation site: .venv/bin/mkdocs build --strict (scripts/docs.sh
# builds it with the API reference and checks every link).
site_name: cdi
site_description: Sensorless collision detection, isolation and reaction for robot arms
docs_dir: docs
site_dir: build/site
theme:
  name: mkdocs
strict: true
extra_css:
  - css/extra.css
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
nav:
  - Home: index.md
  - Theory:
      - Overview: theory/index.md
      - The arm and its momentum: theory/dynamics.md
      - Momentum observers: theory/observers.md
      - The paper's misprints: theory/misprints.md
      - The dynamic threshold (eq. 15): theory/threshold.md
      - Isolation: theory/isolation.md
      - The GLR and its covariance: theory/glr.md
      - Identification: theory/identification.md
      - The statistical limit: theory/statistical-limit.md
      - Reaction: theory/reaction.md
      - The fault model: theory/faults.md
      - References: theory/references.md
  - Guides:
      - Run the paper benchmark: guides/paper-benchmark.md
      - Run and read a sweep: guides/sweep.md
      - Bring your own recording: guides/recording.md
      - Add a detector: guides/add-detector.md
      - Deploy on several hosts: guides/hosts.md
      - Run sweeps on a cluster: guides/cluster.md
      - Bring your own robot (URDF): guides/own-robot.md
      - Planar arms (arm YAML): guides/robot.md
      - Use cdi in your project: guides/cmake-package.md
      - Secure the bus: guides/security.md
  - Reference:
      - Apps: reference/apps.md
      - Configuration keys: reference/config.md
      - Messages: reference/messages.md
      - Processes and channels: reference/processes.md
      - Recording and logs: reference/recording.md
      - The sweep report: reference/sweep-report.md
      - Benchmarks: reference/benchmarks.md
      - Choices: reference/choices.md
      - Glossary: reference/glossary.md
      - Known problems: reference/known-problems.md
      - C++ API (Doxygen): reference/api.md
      - Data safety: reference/safety.md
  - Results:
      - Paper benchmark: results/paper.md
      - Detection sweep: results/sweep.md
      - Robots: results/robots.md
      - Robots sweep: results/robots-sweep.md
      - False alarms and calibration accuracy: results/false-alarms.md
