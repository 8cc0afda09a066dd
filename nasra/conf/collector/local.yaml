# @package controller.hparams.collector
# TorchRL's Collector steps the one batched env of the training process (the default until session 34; now
# collector=processes, which trained faster on the 2-core host: nasra bench, session 34).
kind: local
