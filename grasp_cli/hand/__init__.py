"""The hand: finger chains and the palm (``chains``), hands from URDF files (``urdf``) and the
collision bodies of its links (``collision``)."""
