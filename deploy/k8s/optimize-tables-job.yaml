# The tables of an optimisation once every generation is merged (see
# optimize-step-job.yaml).
apiVersion: batch/v1
kind: Job
metadata:
  name: stewart-@TAG@-tables
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: stewart
          image: registry.example.org/stewart:latest
          workingDir: /data
          command: ["stewart", "run", "@STUDY@", "--out", "@OUT@", "--progress", "plain"]
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: stewart-data
