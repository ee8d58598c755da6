site_name: uav-risk
site_description: Online risk assessment and replanning for urban UAVs, as a ROS 2 node graph
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections, navigation.top, content.code.copy, search.highlight]
  palette: {primary: indigo}
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Fly your own scenario: scenarios.md
  - The paper's experiments: experiments.md
  - Bring your own planner: tutorial.md
  - The method:
      - The vehicle: vehicle.md
      - The onboard estimator: estimator.md
      - Prediction and risk: prediction.md
      - Replanning: replanning.md
  - Using it:
      - Topics and frames: topics.md
      - Node parameters: parameters.md
      - Watching a flight: watching.md
  - Design: design.md
  - Studies:
      - The campaign: studies/campaign.md
      - The risk as a detector: studies/detector.md
      - The fault study: studies/fault-study.md
      - The fault report and the reflex: studies/fault-report.md
      - The battery fault study: studies/battery-fault-study.md
      - The wind sweep: studies/wind-sweep.md
      - A fleet: studies/fleet.md
      - Reliability and security: studies/reliability.md
      - Performance: studies/performance.md
  - API reference:
      - uav_model: api/model.md
      - uav_interfaces: api/interfaces.md
      - uav_sim_node: api/sim.md
      - estimator_node: api/estimator.md
      - cloud_planner_node: api/cloud.md
  - Changelog: changelog.md
exclude_docs: |
  /**/table.md
  /fault_study/*.md
  /fleet_graph/README.md
  /_*.md
  /generated/
markdown_extensions:
  - tables
  - admonition
  - attr_list
  - toc: {permalink: true}
  - pymdownx.superfences
  - pymdownx.snippets: {base_path: ["."], check_paths: true}
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: ["."]
          options:
            docstring_style: sphinx
            show_submodules: true
            show_source: false
            members_order: source
            heading_level: 2
