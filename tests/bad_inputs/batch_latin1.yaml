# a batch, saved as Latin-1 (café)
template: ../../scenarios/mug.yaml
objects: []
