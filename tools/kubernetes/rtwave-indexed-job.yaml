# A Kubernetes Indexed Job rendering rtwave's parts (SPEC §12): each pod gets $JOB_COMPLETION_INDEX
# and renders part K of `completions`; `--shard 8` says how many parts there are. A still's parts go
# to parts/ on the shared volume; once the Job completes, one `rtwave merge` makes the image:
#   kubectl apply -f tools/kubernetes/rtwave-indexed-job.yaml
#   kubectl wait --for=condition=complete job/rtwave-poster --timeout=24h
#   kubectl run rtwave-merge --rm -i --restart=Never --image=IMAGE --overrides=... -- \
#     rtwave merge /work/parts/poster_*.exr -o /work/poster.png
# For a sequence, replace the arguments with `--frames 0:239 --fps 24 -o /work/frames/f_%04d.png`:
# no merge. rtwave exits 3 when a part has nothing left to do (an earlier try finished its outputs):
# the container's shell counts that as success. IMAGE is an image with rtwave and ./setup.sh's
# packages. backoffLimitPerIndex needs Kubernetes 1.29 or later.
# (Documented, not tested here: the Slurm path is, in tests/cluster/slurm_test.sh.)
apiVersion: batch/v1
kind: Job
metadata:
  name: rtwave-poster
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2      # a failed part is retried alone
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: render
          image: IMAGE
          command: [sh, -c, 'rtwave render atrium --size 7680x4320 --spp 1024 --tonemap agx --shard 8
                                -o /work/parts/poster_%02d.exr; s=$?; [ $s -eq 3 ] && exit 0; exit $s']
          resources:
            limits: {nvidia.com/gpu: 1}   # drop for CPU nodes (lavapipe)
          volumeMounts: [{name: work, mountPath: /work}]
      volumes:
        - name: work
          persistentVolumeClaim: {claimName: rtwave-work}
