# Runnable pipelines; installed as scripts, tested from tests/.
