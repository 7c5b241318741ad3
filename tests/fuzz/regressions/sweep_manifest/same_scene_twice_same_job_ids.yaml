scenes: [../office_static.yaml, ../sweeps/../office_static.yaml]
