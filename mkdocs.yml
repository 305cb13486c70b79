# The API reference, generated from the docstrings: mkdocs build --strict (pip install -e '.[docs]').
site_name: supercav-env
site_description: Depth control of a supercavitating vehicle as a Gymnasium environment
docs_dir: docs
site_dir: site
exclude_docs: |
  benchmark/*.csv
  benchmark/*.json
nav:
  - Home: reference/index.md
  - The model: model.md
  - The physics core: physics.md
  - API:
      - supercav_env: reference/supercav_env.md
      - baselines: reference/baselines.md
      - train: reference/train.md
  - Results:
      - Benchmark: benchmark/benchmark.md
      - Figures' check: figures/summary.md
  - Robust baselines: robust-baselines.md
  - Learned agents: agents.md
  - Other RL libraries: compatibility.md
  - Sweeps: sweeps.md
  - Performance notes: performance.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: google
            show_source: false
            members_order: source
            show_root_heading: true
            show_if_no_docstring: false
            merge_init_into_class: true
markdown_extensions:
  - tables
  - toc:
      permalink: true
