"""The robot descriptions shipped with cheetah3, as package data (installed as
``cheetah3.models``): the generated URDFs of the Cheetah 3 and the Mini
Cheetah (``generate_mit_urdf.py``) and one robot file per robot under
``robots/`` for what a URDF does not say. Read them through
``cheetah3.package_data``."""
