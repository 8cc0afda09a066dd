# @package controller.hparams.collector
# The default: TorchRL's Collector steps the one batched env of the training process.
kind: local
