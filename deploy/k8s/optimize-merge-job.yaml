# The merge of one generation's shares (see optimize-step-job.yaml).
apiVersion: batch/v1
kind: Job
metadata:
  name: stewart-@TAG@-merge-@UNIT@
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: stewart
          image: registry.example.org/stewart:latest
          workingDir: /data
          command: ["sh", "-c", "stewart merge @OUT@/shard-*-of-@SHARDS@ --out @OUT@"]
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: stewart-data
