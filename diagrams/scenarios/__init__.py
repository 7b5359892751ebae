"""The shipped scenarios, as package data (installed as
``cheetah3.diagrams.scenarios``): one YAML file per behaviour of the paper and
one per robot under ``robots/``. ``cheetah3.package_data.scenario_path`` finds
one by name."""
