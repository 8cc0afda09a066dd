kind: state  # noisy true part and seat poses (noise group); vision kinds come with the perception issue
