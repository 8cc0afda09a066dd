kind: state  # noisy true part and seat poses (noise group): the fast default
