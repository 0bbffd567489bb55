# One journal unit of an optimisation as a Kubernetes Indexed Job: pod K of N
# evaluates its share of the next unit (the candidates whose index is
# K modulo N) into OUT/shard-K-of-N on the shared volume; then
# optimize-merge-job.yaml merges the shares into OUT/journal.jsonl.
# deploy/k8s/optimize.sh applies both for every journal unit (a batch of
# `population` candidates; @TAG@, @UNIT@, @STUDY@, @OUT@ and @SHARDS@ are
# filled in by it), and at the end
# optimize-tables-job.yaml, `stewart run` without a shard, writes the tables,
# which equal the run on one machine.
#
# `stewart run` takes the shard index from JOB_COMPLETION_INDEX and the
# count from STEWART_SHARD_COUNT, which must equal `completions`.
apiVersion: batch/v1
kind: Job
metadata:
  name: stewart-@TAG@-step-@UNIT@
spec:
  completionMode: Indexed
  completions: @SHARDS@
  parallelism: @SHARDS@
  backoffLimit: 16          # a retried pod finds its share done, or evaluates it again
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: stewart
          image: registry.example.org/stewart:latest   # an image with the stewart binary
          workingDir: /data
          command: ["stewart", "run", "@STUDY@", "--out", "@OUT@", "--progress", "plain", "--threads", "2"]
          env:
            - name: STEWART_SHARD_COUNT
              value: "@SHARDS@"
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {cpu: "2", memory: 2Gi}
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: stewart-data   # holds studies/ and receives results/
