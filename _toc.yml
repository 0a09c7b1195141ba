# Table of contents (Jupyter Book v1, sphinx-external-toc).
# Reference: https://jupyterbook.org/v1/structure/toc.html
format: jb-book
root: book/intro
parts:
  - caption: Reproducing the paper
    chapters:
      - file: book/gridworld
      - file: book/invariant_feature
      - file: book/skills_options
      - file: book/main_results
  - caption: Beyond the paper
    chapters:
      - file: book/ablation_beta
      - file: book/ablation_intrinsic
      - file: book/sensitivity
      - file: book/stress_tests
      - file: book/failure_remedy
      - file: book/four_rooms
      - file: book/discussion
  - caption: Appendix
    chapters:
      - file: book/compute
      - file: book/data
      - file: book/interpretations
      - file: book/glossary
      # the API reference: an overview, then one page per module
      - file: book/api
        sections:
          - file: book/api/config
          - file: book/api/engine
            sections:
              - file: book/api/engine/environment
              - file: book/api/engine/hallway_learner
              - file: book/api/engine/hallway_options
              - file: book/api/engine/invariant_feature
              - file: book/api/engine/macro_actions
              - file: book/api/engine/options
              - file: book/api/engine/planning
              - file: book/api/engine/proposed
              - file: book/api/engine/protocol
              - file: book/api/engine/q_learning
              - file: book/api/engine/records
              - file: book/api/engine/skills
              - file: book/api/engine/smdp_q_learning
              - file: book/api/engine/softmax
          - file: book/api/runs
            sections:
              - file: book/api/runs/cache
              - file: book/api/runs/export
              - file: book/api/runs/files
              - file: book/api/runs/numba_cache
              - file: book/api/runs/protocol
              - file: book/api/runs/provenance
              - file: book/api/runs/resources
              - file: book/api/runs/results
              - file: book/api/runs/scale
              - file: book/api/runs/sweep
              - file: book/api/runs/validate
          - file: book/api/analysis
            sections:
              - file: book/api/analysis/exploration
              - file: book/api/analysis/failure
              - file: book/api/analysis/paths
              - file: book/api/analysis/remedy
              - file: book/api/analysis/rival
              - file: book/api/analysis/rooms_example
              - file: book/api/analysis/stats
              - file: book/api/analysis/stress
              - file: book/api/analysis/sweep_stats
          - file: book/api/book
            sections:
              - file: book/api/book/book_execute
              - file: book/api/book/book_html
              - file: book/api/book/book_runs
              - file: book/api/book/curves
              - file: book/api/book/figures
              - file: book/api/book/interpretations
              - file: book/api/book/presentation
              - file: book/api/book/rooms_figures
              - file: book/api/book/spec_items
              - file: book/api/book/sweep_grids
              - file: book/api/book/verdict_figures
              - file: book/api/book/verdicts
                sections:
                  - file: book/api/book/verdicts/ablation_page
                  - file: book/api/book/verdicts/beta_page
                  - file: book/api/book/verdicts/book
                  - file: book/api/book/verdicts/claims
                  - file: book/api/book/verdicts/claims_exploration
                  - file: book/api/book/verdicts/claims_features
                  - file: book/api/book/verdicts/compute_page
                  - file: book/api/book/verdicts/data_page
                  - file: book/api/book/verdicts/discussion
                  - file: book/api/book/verdicts/failure_page
                  - file: book/api/book/verdicts/findings
                  - file: book/api/book/verdicts/gridworld_page
                  - file: book/api/book/verdicts/intrinsic_page
                  - file: book/api/book/verdicts/invariant_page
                  - file: book/api/book/verdicts/main_page
                  - file: book/api/book/verdicts/registry
                  - file: book/api/book/verdicts/rooms_claims
                  - file: book/api/book/verdicts/rooms_page
                  - file: book/api/book/verdicts/rows
                  - file: book/api/book/verdicts/rules
                  - file: book/api/book/verdicts/runs
                  - file: book/api/book/verdicts/sensitivity_page
                  - file: book/api/book/verdicts/skills_page
                  - file: book/api/book/verdicts/stress_tables
                  - file: book/api/book/verdicts/verdict_store
          - file: book/api/cli
          - file: book/api/gym_env
          - file: book/api/gym_registration
      - file: book/bibliography
